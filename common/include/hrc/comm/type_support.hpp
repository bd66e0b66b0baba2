// The type-support contract between generated IDL code (tools/idlgen) and the DDS backends (common/comm).
// Every IDL struct gets a TypeSupport<T> specialisation from the generator; the backends only use this
// header and cdr.hpp, so they never see a vendor-generated type.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hrc/comm/cdr.hpp"

namespace hrc::comm {

/// Specialised by generated code for every IDL struct. Each specialisation provides:
///   using Type = T;
///   static constexpr std::string_view dds_type_name;   // ROS 2 convention "<pkg>::msg::dds_::<Type>_"
///   static constexpr std::string_view idl_name;        // "<pkg>::msg::<Type>"
///   static constexpr bool keyed;
///   static constexpr std::size_t max_key_size;         // bytes of the key's CDR (big endian, XCDR1), <= 16
///   static void serialize(const T&, cdr::Writer&);     // throws cdr::Error on a bound violation
///   static void deserialize(T&, cdr::Reader&);         // throws cdr::Error, also on a bound violation
///   static void serialize_key(const T&, cdr::Writer&); // key members only, declaration order
///   static std::optional<std::string> validate(const T&); // first bound violation, e.g.
///                                                          // "landmarks: length 22 exceeds bound 21"
template <class T>
struct TypeSupport;

/// A type with generated type support.
template <class T>
concept DdsType = requires { TypeSupport<T>::dds_type_name; };

/// Serialized sample: 4-byte CDR_LE encapsulation header followed by the XCDR1 body (no trailing padding,
/// as Fast DDS 2.9 sends it). Throws cdr::Error on a bound violation.
template <DdsType T>
std::vector<std::uint8_t> to_cdr(const T& sample) {
  std::vector<std::uint8_t> out;
  out.reserve(64);
  cdr::write_encapsulation(out, cdr::Endian::Little);
  cdr::Writer w(out, cdr::Endian::Little);
  TypeSupport<T>::serialize(sample, w);
  return out;
}

/// Deserializes a sample that starts with an encapsulation header (CDR_LE or CDR_BE). Trailing bytes after
/// the body (alignment padding announced in the option bytes) are ignored. Throws cdr::Error.
template <DdsType T>
T from_cdr(const std::uint8_t* data, std::size_t size) {
  const cdr::Endian e = cdr::encapsulation_endian(data, size);
  cdr::Reader r(data + cdr::kEncapsulationSize, size - cdr::kEncapsulationSize, e);
  T sample{};
  TypeSupport<T>::deserialize(sample, r);
  return sample;
}

/// Convenience overload of from_cdr for a byte vector.
template <DdsType T>
T from_cdr(const std::vector<std::uint8_t>& bytes) {
  return from_cdr<T>(bytes.data(), bytes.size());
}

/// RTPS key hash: the key members' XCDR1 big-endian bytes, zero-padded to 16 (the generator guarantees
/// keys of at most 16 bytes, so no MD5 is ever needed). All zero for a keyless type.
/// Matches Fast DDS's generated PubSubType::getKey for keys of <= 16 bytes.
template <DdsType T>
std::array<std::uint8_t, 16> key_hash(const T& sample) {
  std::array<std::uint8_t, 16> hash{};
  if constexpr (TypeSupport<T>::keyed) {
    static_assert(TypeSupport<T>::max_key_size <= 16, "keys must be at most 16 bytes (DDS-INTEROP.md §1.4)");
    std::vector<std::uint8_t> key;
    key.reserve(16);
    cdr::Writer w(key, cdr::Endian::Big);
    TypeSupport<T>::serialize_key(sample, w);
    std::copy_n(key.begin(), std::min<std::size_t>(key.size(), hash.size()), hash.begin());
  }
  return hash;
}

}  // namespace hrc::comm
