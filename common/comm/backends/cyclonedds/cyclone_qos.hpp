#pragma once
// hrc::comm::Qos -> Cyclone DDS QoS, in one place.
#include <dds/dds.h>

#include <memory>

#include "hrc/comm/qos.hpp"

namespace hrc::comm::detail::cyclonedds {

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr to_vendor_qos(const Qos& q, bool writer);

}  // namespace hrc::comm::detail::cyclonedds
