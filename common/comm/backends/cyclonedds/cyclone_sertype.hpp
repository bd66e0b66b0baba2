#pragma once
// A Cyclone DDS sertype whose serdata holds the XCDR1 bytes produced by an hrc type (DDS-INTEROP §6):
// the same C++ type layer drives Cyclone and Fast DDS, no idlc code involved.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <array>
#include <cstdint>
#include <vector>

#include "hrc/comm/detail/type_ops.hpp"

namespace hrc::comm::detail::cyclonedds {

struct HrcSertype {
  ddsi_sertype c;
  const TypeOps* ops;
};

struct HrcSerdata {
  ddsi_serdata c;
  std::vector<std::uint8_t> bytes;  ///< encapsulation header + body, padded to a multiple of 4
  std::uint32_t size{0};            ///< logical size (encapsulation header included)
  std::array<std::uint8_t, 16> key{};
};

/// A new sertype for `ops` (refcount owned by the caller, handed to dds_create_topic_sertype).
ddsi_sertype* make_sertype(const TypeOps& ops);

/// The serialized bytes of a serdata taken with dds_takecdr from a topic of our sertype.
inline const HrcSerdata& as_hrc(const ddsi_serdata* d) { return *reinterpret_cast<const HrcSerdata*>(d); }

}  // namespace hrc::comm::detail::cyclonedds
