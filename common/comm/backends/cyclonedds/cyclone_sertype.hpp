#pragma once
// A Cyclone DDS sertype whose serdata holds the XCDR1 bytes produced by an hrc type (DDS-INTEROP §6):
// the same C++ type layer drives Cyclone and Fast DDS, no idlc code involved.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <array>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "hrc/comm/detail/type_ops.hpp"

namespace hrc::comm::detail::cyclonedds {

struct HrcSertype {
  ddsi_sertype c;
  const TypeOps* ops;
};

/// Leaves new elements uninitialised on resize(n) (resize(n, value) still fills): a sample serialized
/// into its buffer is written once, not zero-filled first (~10 % of a 1 MiB write).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

struct HrcSerdata {
  ddsi_serdata c;
  std::vector<std::uint8_t, DefaultInitAllocator<std::uint8_t>> bytes;  ///< encapsulation header + body, padded to a multiple of 4
  std::uint32_t size{0};            ///< logical size (encapsulation header included)
  std::array<std::uint8_t, 16> key{};
};

/// A new sertype for `ops` (refcount owned by the caller, handed to dds_create_topic_sertype).
ddsi_sertype* make_sertype(const TypeOps& ops);

/// The serialized bytes of a serdata taken with dds_takecdr from a topic of our sertype.
inline const HrcSerdata& as_hrc(const ddsi_serdata* d) { return *reinterpret_cast<const HrcSerdata*>(d); }

}  // namespace hrc::comm::detail::cyclonedds
