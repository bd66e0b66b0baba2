#include "fastdds_qos.hpp"

#include <algorithm>

namespace hrc::comm::detail::fastdds {
namespace dds = eprosima::fastdds::dds;
namespace {

eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds ns) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(ns);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                        static_cast<uint32_t>((ns - s).count()));
}

template <class EndpointQos>
void apply_common(const Qos& q, EndpointQos& e) {
  e.reliability().kind =
      q.reliability == Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  e.durability().kind =
      q.durability == Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  e.history().kind = q.history == History::KeepLast ? dds::KEEP_LAST_HISTORY_QOS : dds::KEEP_ALL_HISTORY_QOS;
  e.history().depth = q.depth;
  auto& rl = e.resource_limits();
  rl.max_samples_per_instance = std::max(rl.max_samples_per_instance, q.depth);
  if (rl.max_samples > 0) rl.max_samples = std::max(rl.max_samples, q.depth * std::max(rl.max_instances, 1));
  if (q.deadline) e.deadline().period = to_duration(*q.deadline);
  if (q.liveliness_lease) {
    e.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    e.liveliness().lease_duration = to_duration(*q.liveliness_lease);
    // The writer must announce faster than the lease (DDS-INTEROP §2): lease / 3.
    e.liveliness().announcement_period = to_duration(*q.liveliness_lease / 3);
  }
  e.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

dds::DataWriterQos to_writer_qos(const Qos& q, dds::DataWriterQos base) {
  apply_common(q, base);
  if (q.reliability == Reliability::Reliable) {
    // Reliable writers assert liveliness themselves (LivelinessTicker), because only a MANUAL_BY_TOPIC
    // assert makes Fast DDS send a HEARTBEAT on demand: a Cyclone reader that missed the writer's first
    // heartbeat drops the fragmented sample in flight when it sees one (docs/dds-interop.md).
    base.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  }
  // Default 3 s heartbeat delays a late Cyclone reader's history by ~3 s (DDS-INTEROP §2).
  base.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  // Report a killed writer as NO_WRITERS on every vendor, not DISPOSED.
  base.writer_data_lifecycle().autodispose_unregistered_instances = false;
  base.data_sharing().off();
  return base;
}

dds::DataReaderQos to_reader_qos(const Qos& q, dds::DataReaderQos base) {
  apply_common(q, base);
  base.data_sharing().off();
  return base;
}

}  // namespace hrc::comm::detail::fastdds
