#pragma once
/// @file type_ops.hpp
/// The untyped view of an IDL type that backends work with: a table of functions built once per type
/// from its generated TypeSupport. Backends never see a C++ message type, and services never see a vendor type.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hrc/comm/cdr.hpp"
#include "hrc/comm/type_support.hpp"

namespace hrc::comm::detail {

struct TypeOps {
  std::string_view type_name;  ///< registered DDS type name ("<pkg>::msg::dds_::<Type>_")
  bool keyed{false};
  std::size_t max_key_size{0};  ///< bytes of the big-endian key CDR (<= 16)
  void* (*create)();
  void (*destroy)(void*);
  /// Appends the 4-byte CDR_LE encapsulation header and the XCDR1 body.
  void (*serialize)(const void* sample, std::vector<std::uint8_t>& out);
  /// Size of what serialize() appends, computed without writing (encapsulation header included).
  std::size_t (*serialized_size)(const void* sample);
  /// Writes header and body into [buf, buf + capacity) and returns the size; throws cdr::Error if it does not fit.
  std::size_t (*serialize_into)(const void* sample, std::uint8_t* buf, std::size_t capacity);
  /// Reads a whole payload (encapsulation header included); throws cdr::Error on malformed data.
  void (*deserialize)(void* sample, const std::uint8_t* data, std::size_t size);
  /// The 16-byte key hash (big-endian key CDR, zero padded); all zero for keyless types.
  std::array<std::uint8_t, 16> (*key_hash)(const void* sample);
  /// The first bound violation of a sample, if any.
  std::optional<std::string> (*validate)(const void* sample);
};

template <DdsType T>
const TypeOps& type_ops() {
  using TS = TypeSupport<T>;
  static const TypeOps ops{
      TS::dds_type_name,
      TS::keyed,
      TS::max_key_size,
      []() -> void* { return new T(); },
      [](void* p) { delete static_cast<T*>(p); },
      [](const void* s, std::vector<std::uint8_t>& out) {
        cdr::write_encapsulation(out, cdr::Endian::Little);
        cdr::Writer w(out, cdr::Endian::Little);
        TS::serialize(*static_cast<const T*>(s), w);
      },
      [](const void* s) {
        auto w = cdr::Writer::counting(cdr::Endian::Little);
        TS::serialize(*static_cast<const T*>(s), w);
        return cdr::kEncapsulationSize + w.position();
      },
      [](const void* s, std::uint8_t* buf, std::size_t capacity) {
        if (capacity < cdr::kEncapsulationSize) throw cdr::Error("cdr: buffer smaller than the encapsulation header");
        std::memcpy(buf, cdr::kCdrLe, cdr::kEncapsulationSize);
        auto w = cdr::Writer::into(buf + cdr::kEncapsulationSize, capacity - cdr::kEncapsulationSize, cdr::Endian::Little);
        TS::serialize(*static_cast<const T*>(s), w);
        return cdr::kEncapsulationSize + w.position();
      },
      [](void* s, const std::uint8_t* data, std::size_t size) {
        const cdr::Endian e = cdr::encapsulation_endian(data, size);
        cdr::Reader r(data + 4, size - 4, e);
        TS::deserialize(*static_cast<T*>(s), r);
      },
      [](const void* s) { return key_hash(*static_cast<const T*>(s)); },
      [](const void* s) { return TS::validate(*static_cast<const T*>(s)); },
  };
  return ops;
}

}  // namespace hrc::comm::detail
