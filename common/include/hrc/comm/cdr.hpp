// Classic CDR (XCDR1 / PLAIN_CDR) encoder and decoder, byte-compatible with Fast CDR 1.0 (DDS_CDR mode)
// and Cyclone DDS XCDR1. Header-only, no vendor dependency.
//
// Wire rules implemented here (OMG DDS-XTypes 1.3, §7.4.1 "PLAIN_CDR"):
//   * every primitive is aligned to its own size (1, 2, 4, 8), measured from the stream origin, which is the
//     first byte after the 4-byte encapsulation header; padding bytes are zero;
//   * bool is one byte 0/1; enums are uint32; strings are uint32 length (including the NUL), bytes, NUL;
//   * sequences are a uint32 element count followed by the elements; arrays are the elements only;
//   * structs have no header and no alignment of their own (members align themselves).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hrc::comm::cdr {

/// Every encoding/decoding failure (truncated data, bad length, bound violation, unknown encapsulation).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Byte order of a CDR stream.
enum class Endian { Little, Big };

/// Byte order of this machine.
constexpr Endian native_endian() noexcept {
  return (std::endian::native == std::endian::little) ? Endian::Little : Endian::Big;
}

/// Encapsulation headers (RTPS 2.3 §10.2: representation identifier, then 2 option bytes).
inline constexpr std::uint8_t kCdrBe[4] = {0x00, 0x00, 0x00, 0x00};
inline constexpr std::uint8_t kCdrLe[4] = {0x00, 0x01, 0x00, 0x00};
/// Size of the encapsulation header in bytes.
inline constexpr std::size_t kEncapsulationSize = 4;

namespace detail {

/// Copies sizeof(T) bytes of `v` to `dst`, swapping them when `swap`.
template <class T>
inline void store(std::uint8_t* dst, T v, bool swap) noexcept {
  std::uint8_t tmp[sizeof(T)];
  std::memcpy(tmp, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) dst[i] = swap ? tmp[sizeof(T) - 1 - i] : tmp[i];
}

template <class T>
inline T load(const std::uint8_t* src, bool swap) noexcept {
  std::uint8_t tmp[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) tmp[i] = swap ? src[sizeof(T) - 1 - i] : src[i];
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return v;
}

}  // namespace detail

/// Writes classic CDR to one of three sinks:
///   * a byte vector, appended to (alignment is relative to out.size() at construction, so a caller may
///     push the encapsulation header first and construct the Writer afterwards);
///   * a fixed buffer (Writer::into): throws cdr::Error rather than write past its capacity;
///   * nothing (Writer::counting): only computes the size, as a serialized-size pass would.
class Writer {
 public:
  /// @param out  buffer to append to (kept by reference; must outlive the Writer)
  explicit Writer(std::vector<std::uint8_t>& out, Endian e = Endian::Little)
      : vec_(&out), base_(out.size()), origin_(out.size()), swap_(e != native_endian()), endian_(e) {}

  /// Writes into [buf, buf + capacity); the stream origin (for alignment) is `buf`.
  static Writer into(std::uint8_t* buf, std::size_t capacity, Endian e = Endian::Little) {
    return Writer(buf, capacity, e);
  }
  /// Writes nothing; position() is the size the same calls would have produced.
  static Writer counting(Endian e = Endian::Little) { return Writer(nullptr, 0, e); }

  void write(bool v) { put_byte(v ? 1 : 0); }
  void write(char v) { put_byte(static_cast<std::uint8_t>(v)); }
  void write(std::int8_t v) { put_byte(static_cast<std::uint8_t>(v)); }
  void write(std::uint8_t v) { put_byte(v); }
  void write(std::int16_t v) { put(v); }
  void write(std::uint16_t v) { put(v); }
  void write(std::int32_t v) { put(v); }
  void write(std::uint32_t v) { put(v); }
  void write(std::int64_t v) { put(v); }
  void write(std::uint64_t v) { put(v); }
  void write(float v) { put(v); }
  void write(double v) { put(v); }

  /// Enumerations travel as uint32.
  template <class E>
    requires std::is_enum_v<E>
  void write_enum(E v) {
    put(static_cast<std::uint32_t>(v));
  }

  /// uint32 length including the terminating NUL, the bytes, the NUL. An empty string is 01 00 00 00 00.
  void write_string(std::string_view s) {
    if (s.size() >= 0xFFFFFFFFu) throw Error("cdr: string too long to encode");
    put(static_cast<std::uint32_t>(s.size() + 1));
    if (std::uint8_t* p = claim(s.size() + 1)) {
      if (!s.empty()) std::memcpy(p, s.data(), s.size());
      p[s.size()] = 0;
    }
  }

  /// Sequence element count.
  void write_length(std::uint32_t n) { put(n); }

  /// Raw bytes (octet arrays and sequences); no alignment.
  void write_bytes(const std::uint8_t* data, std::size_t n) {
    if (n == 0) return;
    if (std::uint8_t* p = claim(n)) std::memcpy(p, data, n);
  }

  /// Inserts zero padding so that the next byte is aligned to `n` (1, 2, 4 or 8) relative to the origin.
  void align(std::size_t n) {
    const std::size_t pad = (n - (position() % n)) % n;
    if (pad == 0) return;
    if (std::uint8_t* p = claim(pad)) std::memset(p, 0, pad);
  }

  /// Bytes written since the origin.
  [[nodiscard]] std::size_t position() const noexcept { return end_ - origin_; }
  [[nodiscard]] Endian endian() const noexcept { return endian_; }

 private:
  Writer(std::uint8_t* buf, std::size_t capacity, Endian e)
      : buf_(buf), capacity_(capacity), counting_(buf == nullptr), swap_(e != native_endian()), endian_(e) {}

  /// Room for `n` more bytes: where to write them, or nullptr when only counting.
  std::uint8_t* claim(std::size_t n) {
    const std::size_t at = end_;
    end_ += n;
    if (vec_) {
      vec_->resize(base_ + (end_ - origin_));
      return vec_->data() + base_ + (at - origin_);
    }
    if (counting_) return nullptr;
    if (end_ > capacity_) {
      end_ = at;
      throw Error("cdr: sample needs more than the " + std::to_string(capacity_) + "-byte buffer");
    }
    return buf_ + at;
  }
  void put_byte(std::uint8_t v) {
    if (std::uint8_t* p = claim(1)) *p = v;
  }
  template <class T>
  void put(T v) {
    align(sizeof(T));
    if (std::uint8_t* p = claim(sizeof(T))) detail::store(p, v, swap_);
  }

  std::vector<std::uint8_t>* vec_{nullptr};  // vector sink
  std::size_t base_{0};                       // vector sink: out.size() at construction
  std::uint8_t* buf_{nullptr};                // fixed-buffer sink
  std::size_t capacity_{0};
  bool counting_{false};
  std::size_t origin_{0};  // stream position of the origin
  std::size_t end_{origin_};  // stream position of the next byte
  bool swap_;
  Endian endian_;
};

/// Reads classic CDR from a byte range (the data after the encapsulation header). Never reads out of bounds;
/// every failure throws cdr::Error naming what failed and the offset (relative to `data`).
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, Endian e)
      : data_(data), size_(data == nullptr ? 0 : size), swap_(e != native_endian()), endian_(e) {}

  void read(bool& v) {
    need(1, "bool");
    const std::uint8_t b = data_[pos_];
    if (b > 1) fail("bool", "value " + std::to_string(b) + " is neither 0 nor 1");
    v = (b == 1);
    ++pos_;
  }
  void read(char& v) { v = static_cast<char>(byte("char")); }
  void read(std::int8_t& v) { v = static_cast<std::int8_t>(byte("int8")); }
  void read(std::uint8_t& v) { v = byte("uint8"); }
  void read(std::int16_t& v) { get(v, "int16"); }
  void read(std::uint16_t& v) { get(v, "uint16"); }
  void read(std::int32_t& v) { get(v, "int32"); }
  void read(std::uint32_t& v) { get(v, "uint32"); }
  void read(std::int64_t& v) { get(v, "int64"); }
  void read(std::uint64_t& v) { get(v, "uint64"); }
  void read(float& v) { get(v, "float"); }
  void read(double& v) { get(v, "double"); }

  /// Reads a uint32 enumerator value (range checking is the caller's job: it knows the enumerators).
  std::uint32_t read_enum_value() {
    std::uint32_t v = 0;
    get(v, "enum");
    return v;
  }

  /// Accepts length 0 as the empty string; rejects a length beyond the data and a missing NUL terminator.
  void read_string(std::string& s) {
    std::uint32_t n = 0;
    get(n, "string length");
    const std::size_t at = pos_;
    if (n > remaining()) fail("string", "length " + std::to_string(n) + " exceeds the " +
                                            std::to_string(remaining()) + " remaining bytes", at - 4);
    if (n == 0) {
      s.clear();
      return;
    }
    if (data_[pos_ + n - 1] != 0) fail("string", "missing NUL terminator", at);
    s.assign(reinterpret_cast<const char*>(data_ + pos_), n - 1);
    pos_ += n;
  }

  /// Reads a sequence element count and rejects it if `n * min_element_size` exceeds the remaining bytes
  /// (each element needs at least `min_element_size` bytes on the wire; 1 for the plain "length" check).
  std::uint32_t read_length(std::size_t min_element_size = 1) {
    std::uint32_t n = 0;
    get(n, "sequence length");
    const std::size_t per = min_element_size == 0 ? 1 : min_element_size;
    if (n > remaining() / per)
      fail("sequence", "length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) +
                           " remaining bytes", pos_ - 4);
    return n;
  }

  /// Raw bytes (octet arrays and sequences); no alignment.
  void read_bytes(std::uint8_t* dst, std::size_t n) {
    need(n, "octets");
    if (n != 0) std::memcpy(dst, data_ + pos_, n);
    pos_ += n;
  }

  /// Skips padding so that the next byte is aligned to `n` relative to the origin.
  void align(std::size_t n) {
    const std::size_t pad = (n - (pos_ % n)) % n;
    if (pad > remaining()) fail("padding", "truncated");
    pos_ += pad;
  }

  /// Throws cdr::Error with "cdr: <what> at offset <pos>: <why>".
  [[noreturn]] void fail(std::string_view what, std::string_view why) const { fail(what, why, pos_); }
  [[noreturn]] void fail(std::string_view what, std::string_view why, std::size_t at) const {
    throw Error("cdr: " + std::string(what) + " at offset " + std::to_string(at) + ": " + std::string(why));
  }

  [[nodiscard]] std::size_t remaining() const noexcept { return size_ - pos_; }
  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] Endian endian() const noexcept { return endian_; }

 private:
  void need(std::size_t n, std::string_view what) const {
    if (n > remaining())
      fail(what, "truncated (need " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left)");
  }
  std::uint8_t byte(std::string_view what) {
    need(1, what);
    return data_[pos_++];
  }
  template <class T>
  void get(T& v, std::string_view what) {
    align(sizeof(T));
    need(sizeof(T), what);
    v = detail::load<T>(data_ + pos_, swap_);
    pos_ += sizeof(T);
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
  Endian endian_;
};

/// Byte order announced by an encapsulation header. Accepts CDR_BE (00 00) and CDR_LE (00 01) only; the two
/// option bytes are ignored (Cyclone uses them for trailing padding). Throws on short or unknown headers.
inline Endian encapsulation_endian(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kEncapsulationSize)
    throw Error("cdr: encapsulation header at offset 0: truncated (" + std::to_string(size) + " bytes)");
  if (data[0] == 0x00 && data[1] == 0x00) return Endian::Big;
  if (data[0] == 0x00 && data[1] == 0x01) return Endian::Little;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id = {kHex[data[0] >> 4], kHex[data[0] & 15], kHex[data[1] >> 4], kHex[data[1] & 15]};
  throw Error("cdr: encapsulation header at offset 0: unsupported representation 0x" + id +
              " (only CDR_BE 0x0000 and CDR_LE 0x0001, i.e. XCDR1 @final, are accepted)");
}

/// Appends the 4-byte encapsulation header for classic CDR in the given byte order.
inline void write_encapsulation(std::vector<std::uint8_t>& out, Endian e) {
  const std::uint8_t* h = (e == Endian::Little) ? kCdrLe : kCdrBe;
  out.insert(out.end(), h, h + kEncapsulationSize);
}

}  // namespace hrc::comm::cdr
