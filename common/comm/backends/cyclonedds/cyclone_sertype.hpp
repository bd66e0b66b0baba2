#pragma once
// A Cyclone DDS sertype whose serdata holds the XCDR1 bytes produced by an hrc type (DDS-INTEROP §6):
// the same C++ type layer drives Cyclone and Fast DDS, no idlc code involved.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <array>
#include <cstdint>
#include <memory>

#include "hrc/comm/detail/type_ops.hpp"

namespace hrc::comm::detail::cyclonedds {

struct HrcSertype {
  ddsi_sertype c;
  const TypeOps* ops;
};

/// The serialized bytes of one serdata: up to kInline bytes live inside the serdata itself, so a small
/// sample costs one allocation as in Cyclone's own serdata; larger ones take one heap block. reset()
/// never zero-fills: every caller writes the whole buffer (body, then padding) right after.
class SerBuffer {
 public:
  static constexpr std::size_t kInline = 192;

  SerBuffer() = default;
  SerBuffer(const SerBuffer&) = delete;
  SerBuffer& operator=(const SerBuffer&) = delete;

  /// Discards the contents and returns room for n bytes (uninitialised).
  std::uint8_t* reset(std::size_t n) {
    if (n > kInline && n > heap_capacity_) {
      heap_.reset(new std::uint8_t[n]);  // default-initialised: no zero-fill
      heap_capacity_ = n;
    }
    size_ = n;
    return data();
  }
  std::uint8_t* data() { return size_ > kInline ? heap_.get() : inline_; }
  const std::uint8_t* data() const { return size_ > kInline ? heap_.get() : inline_; }
  std::size_t size() const { return size_; }

 private:
  std::uint8_t inline_[kInline];
  std::unique_ptr<std::uint8_t[]> heap_;
  std::size_t heap_capacity_{0};
  std::size_t size_{0};
};

struct HrcSerdata {
  ddsi_serdata c;
  SerBuffer bytes;                  ///< encapsulation header + body, padded to a multiple of 4
  std::uint32_t size{0};            ///< logical size (encapsulation header included)
  std::array<std::uint8_t, 16> key{};
};

/// A new sertype for `ops` (refcount owned by the caller, handed to dds_create_topic_sertype).
ddsi_sertype* make_sertype(const TypeOps& ops);

/// The serialized bytes of a serdata taken with dds_takecdr from a topic of our sertype.
inline const HrcSerdata& as_hrc(const ddsi_serdata* d) { return *reinterpret_cast<const HrcSerdata*>(d); }

}  // namespace hrc::comm::detail::cyclonedds
