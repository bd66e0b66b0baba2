#include "cyclone_qos.hpp"

namespace hrc::comm::detail::cyclonedds {

QosPtr to_vendor_qos(const Qos& q, bool writer) {
  QosPtr out(dds_create_qos());
  dds_qos_t* p = out.get();
  dds_qset_reliability(p, q.reliability == Reliability::Reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(p, q.durability == Durability::TransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                      : DDS_DURABILITY_VOLATILE);
  const auto kind = q.history == History::KeepLast ? DDS_HISTORY_KEEP_LAST : DDS_HISTORY_KEEP_ALL;
  dds_qset_history(p, kind, q.depth);
  if (q.durability == Durability::TransientLocal) {
    // Cyclone serves late joiners from durability_service.history (default depth 1!), DDS-INTEROP §2.
    dds_qset_durability_service(p, 0, kind, q.depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  if (q.deadline) dds_qset_deadline(p, q.deadline->count());
  if (q.liveliness_lease) dds_qset_liveliness(p, DDS_LIVELINESS_AUTOMATIC, q.liveliness_lease->count());
  if (writer) dds_qset_writer_data_lifecycle(p, false);  // a lost writer is NO_WRITERS, not DISPOSED
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;  // Fast DDS 2.9 only speaks XCDR1
  dds_qset_data_representation(p, 1, &xcdr1);
  return out;
}

}  // namespace hrc::comm::detail::cyclonedds
