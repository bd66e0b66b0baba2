// cdr::Writer / cdr::Reader against hand-computed XCDR1 byte vectors, and their error paths.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hrc/comm/cdr.hpp"

namespace cdr = hrc::comm::cdr;
using Bytes = std::vector<std::uint8_t>;

namespace {

/// Writer with the 4-byte CDR_LE header already pushed (origin after it), as to_cdr() does.
struct LeStream {
  Bytes out;
  cdr::Writer w;
  LeStream() : out(), w((cdr::write_encapsulation(out, cdr::Endian::Little), out)) {}
};

}  // namespace

TEST(CdrWriter, AlignmentIsRelativeToOriginAfterEncapsulationHeader) {
  LeStream s;
  s.w.write(std::uint8_t{0xAB});
  s.w.write(std::uint32_t{2});
  s.w.write(std::uint16_t{0x0102});
  s.w.write(true);
  s.w.write(std::int32_t{-1});
  EXPECT_EQ(s.out, (Bytes{0x00, 0x01, 0x00, 0x00,            // CDR_LE
                          0xAB, 0x00, 0x00, 0x00,            // uint8 + 3 padding
                          0x02, 0x00, 0x00, 0x00,            // uint32
                          0x02, 0x01, 0x01, 0x00,            // uint16, bool, 1 padding
                          0xFF, 0xFF, 0xFF, 0xFF}));         // int32
}

TEST(CdrWriter, OriginIsOutSizeAtConstruction) {
  Bytes out{0xEE, 0xEE, 0xEE};  // arbitrary prefix, not a multiple of 4
  cdr::Writer w(out);
  w.write(std::uint8_t{1});
  w.write(std::uint32_t{5});
  EXPECT_EQ(out, (Bytes{0xEE, 0xEE, 0xEE, 0x01, 0x00, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00}));
  EXPECT_EQ(w.position(), 8u);
}

TEST(CdrWriter, EightByteTypesAlignToEight) {
  LeStream s;
  s.w.write(std::uint8_t{1});
  s.w.write(1.0);
  s.w.write(std::int32_t{7});
  s.w.write(std::uint64_t{0x0102030405060708ULL});
  EXPECT_EQ(s.out, (Bytes{0x00, 0x01, 0x00, 0x00,
                          0x01, 0, 0, 0, 0, 0, 0, 0,                          // uint8 + 7 padding
                          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,     // 1.0
                          0x07, 0x00, 0x00, 0x00, 0, 0, 0, 0,                 // int32 + 4 padding
                          0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01}));  // uint64
}

TEST(CdrWriter, Strings) {
  LeStream s;
  s.w.write_string("");
  s.w.write_string("ab");
  s.w.write_string("x");
  EXPECT_EQ(s.out, (Bytes{0x00, 0x01, 0x00, 0x00,
                          0x01, 0x00, 0x00, 0x00, 0x00,                 // "" = length 1 + NUL
                          0x00, 0x00, 0x00,                             // padding to 4
                          0x03, 0x00, 0x00, 0x00, 'a', 'b', 0x00,       // "ab"
                          0x00,                                         // padding
                          0x02, 0x00, 0x00, 0x00, 'x', 0x00}));
}

TEST(CdrWriter, SequencesAndOctets) {
  LeStream s;
  s.w.write_length(2);
  s.w.write(std::int16_t{1});
  s.w.write(std::int16_t{-2});
  s.w.write_length(3);
  const std::uint8_t octets[] = {9, 8, 7};
  s.w.write_bytes(octets, 3);
  s.w.write_length(0);
  EXPECT_EQ(s.out, (Bytes{0x00, 0x01, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0xFE, 0xFF,
                          0x03, 0x00, 0x00, 0x00, 9, 8, 7, 0x00, 0x00, 0x00, 0x00, 0x00}));
}

TEST(CdrWriter, BigEndian) {
  Bytes out;
  cdr::write_encapsulation(out, cdr::Endian::Big);
  cdr::Writer w(out, cdr::Endian::Big);
  w.write(std::uint32_t{0x01020304});
  w.write(std::int16_t{-2});
  w.write(1.0f);
  w.write_string("hi");
  EXPECT_EQ(out, (Bytes{0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0xFF, 0xFE, 0x00, 0x00,
                        0x3F, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 'h', 'i', 0x00}));
}

TEST(CdrWriter, EnumIsUint32) {
  enum class E : std::uint32_t { A, B, C };
  LeStream s;
  s.w.write(std::uint8_t{0});
  s.w.write_enum(E::C);
  EXPECT_EQ(s.out, (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00}));
}

TEST(CdrReader, ReadsBackEveryPrimitiveInBothEndians) {
  for (auto e : {cdr::Endian::Little, cdr::Endian::Big}) {
    Bytes out;
    cdr::Writer w(out, e);
    w.write(true);
    w.write('z');
    w.write(std::int8_t{-5});
    w.write(std::uint8_t{250});
    w.write(std::numeric_limits<std::int16_t>::min());
    w.write(std::uint16_t{65535});
    w.write(std::numeric_limits<std::int32_t>::min());
    w.write(std::uint32_t{0xDEADBEEF});
    w.write(std::numeric_limits<std::int64_t>::min());
    w.write(std::numeric_limits<std::uint64_t>::max());
    w.write(-1.5f);
    w.write(std::numeric_limits<double>::denorm_min());
    w.write_string("Grüße ✓ 東京");
    cdr::Reader r(out.data(), out.size(), e);
    bool b{};
    char c{};
    std::int8_t i8{};
    std::uint8_t u8{};
    std::int16_t i16{};
    std::uint16_t u16{};
    std::int32_t i32{};
    std::uint32_t u32{};
    std::int64_t i64{};
    std::uint64_t u64{};
    float f{};
    double d{};
    std::string s;
    r.read(b), r.read(c), r.read(i8), r.read(u8), r.read(i16), r.read(u16), r.read(i32), r.read(u32);
    r.read(i64), r.read(u64), r.read(f), r.read(d), r.read_string(s);
    EXPECT_TRUE(b);
    EXPECT_EQ(c, 'z');
    EXPECT_EQ(i8, -5);
    EXPECT_EQ(u8, 250);
    EXPECT_EQ(i16, std::numeric_limits<std::int16_t>::min());
    EXPECT_EQ(u16, 65535);
    EXPECT_EQ(i32, std::numeric_limits<std::int32_t>::min());
    EXPECT_EQ(u32, 0xDEADBEEF);
    EXPECT_EQ(i64, std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(u64, std::numeric_limits<std::uint64_t>::max());
    EXPECT_EQ(f, -1.5f);
    EXPECT_EQ(d, std::numeric_limits<double>::denorm_min());
    EXPECT_EQ(s, "Grüße ✓ 東京");
    EXPECT_EQ(r.remaining(), 0u);
  }
}

TEST(CdrReader, AcceptsZeroLengthStringAsEmpty) {
  const Bytes in{0x00, 0x00, 0x00, 0x00};
  cdr::Reader r(in.data(), in.size(), cdr::Endian::Little);
  std::string s = "junk";
  r.read_string(s);
  EXPECT_EQ(s, "");
}

namespace {

/// Runs `f` on a Reader over `in` and returns the cdr::Error message ("" if nothing was thrown).
template <class F>
std::string error_of(const Bytes& in, F f) {
  cdr::Reader r(in.data(), in.size(), cdr::Endian::Little);
  try {
    f(r);
  } catch (const cdr::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CdrReader, TruncatedPrimitive) {
  const auto msg = error_of({0x01, 0x02, 0x03}, [](cdr::Reader& r) {
    std::uint32_t v;
    r.read(v);
  });
  EXPECT_NE(msg.find("uint32 at offset 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(CdrReader, TruncatedPadding) {
  const auto msg = error_of({0x01, 0x00}, [](cdr::Reader& r) {
    std::uint8_t a;
    double d;
    r.read(a);
    r.read(d);
  });
  EXPECT_NE(msg.find("offset 1"), std::string::npos) << msg;
}

TEST(CdrReader, StringLengthBeyondRemaining) {
  const auto msg = error_of({0x10, 0x00, 0x00, 0x00, 'a', 0x00}, [](cdr::Reader& r) {
    std::string s;
    r.read_string(s);
  });
  EXPECT_NE(msg.find("string at offset 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("length 16 exceeds the 2 remaining bytes"), std::string::npos) << msg;
}

TEST(CdrReader, StringMissingNul) {
  const auto msg = error_of({0x02, 0x00, 0x00, 0x00, 'a', 'b'}, [](cdr::Reader& r) {
    std::string s;
    r.read_string(s);
  });
  EXPECT_NE(msg.find("missing NUL"), std::string::npos) << msg;
}

TEST(CdrReader, SequenceLengthBeyondRemaining) {
  const Bytes in{0xFF, 0xFF, 0xFF, 0x7F, 0x00};
  EXPECT_NE(error_of(in, [](cdr::Reader& r) { r.read_length(); }).find("length 2147483647 exceeds"),
            std::string::npos);
  // With a per-element minimum: 2 doubles need 16 bytes, only 8 remain.
  const Bytes two{0x02, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_NE(error_of(two, [](cdr::Reader& r) { r.read_length(8); }), "");
  EXPECT_EQ(error_of(two, [](cdr::Reader& r) { r.read_length(4); }), "");
}

TEST(CdrReader, BoolMustBeZeroOrOne) {
  EXPECT_NE(error_of({0x02}, [](cdr::Reader& r) {
              bool b;
              r.read(b);
            }).find("neither 0 nor 1"),
            std::string::npos);
}

TEST(CdrReader, NullDataIsEmpty) {
  cdr::Reader r(nullptr, 100, cdr::Endian::Little);
  EXPECT_EQ(r.remaining(), 0u);
  std::uint8_t b;
  EXPECT_THROW(r.read(b), cdr::Error);
}

TEST(CdrEncapsulation, AcceptsLeAndBeOnly) {
  EXPECT_EQ(cdr::encapsulation_endian(cdr::kCdrLe, 4), cdr::Endian::Little);
  EXPECT_EQ(cdr::encapsulation_endian(cdr::kCdrBe, 4), cdr::Endian::Big);
  const std::uint8_t padded[] = {0x00, 0x01, 0x00, 0x03};  // options = 3 padding bytes (Cyclone)
  EXPECT_EQ(cdr::encapsulation_endian(padded, 4), cdr::Endian::Little);
  const std::uint8_t pl_cdr[] = {0x00, 0x03, 0x00, 0x00};
  const std::uint8_t xcdr2[] = {0x00, 0x07, 0x00, 0x00};
  EXPECT_THROW(cdr::encapsulation_endian(pl_cdr, 4), cdr::Error);
  EXPECT_THROW(cdr::encapsulation_endian(xcdr2, 4), cdr::Error);
  EXPECT_THROW(cdr::encapsulation_endian(cdr::kCdrLe, 3), cdr::Error);
  EXPECT_THROW(cdr::encapsulation_endian(nullptr, 0), cdr::Error);
  try {
    cdr::encapsulation_endian(xcdr2, 4);
  } catch (const cdr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("0x0007"), std::string::npos) << e.what();
  }
}

TEST(CdrEncapsulation, WriteEncapsulation) {
  Bytes le, be;
  cdr::write_encapsulation(le, cdr::Endian::Little);
  cdr::write_encapsulation(be, cdr::Endian::Big);
  EXPECT_EQ(le, (Bytes{0x00, 0x01, 0x00, 0x00}));
  EXPECT_EQ(be, (Bytes{0x00, 0x00, 0x00, 0x00}));
}

// The same calls through the three sinks: counting gives the vector's size, a fixed buffer the same
// bytes, and a buffer one byte too small is refused without writing past it.
TEST(CdrWriter, CountingAndFixedBufferSinksMatchTheVectorSink) {
  auto write_all = [](cdr::Writer& w) {
    w.write(std::uint8_t{0xAB});
    w.write(std::uint32_t{2});  // 3 bytes of padding before it
    w.write_string("hé");       // uint32 4, then 'h', 0xC3, 0xA9, NUL
    w.write(double{1.5});       // at offset 16: already aligned to 8
    const std::uint8_t raw[3] = {1, 2, 3};
    w.write_bytes(raw, 3);
  };
  Bytes vec;
  cdr::Writer wv(vec);
  write_all(wv);
  ASSERT_EQ(vec.size(), 4u + 4 + 4 + 4 + 8 + 3);  // uint8+pad, uint32, length, "hé" + NUL, double, bytes

  auto wc = cdr::Writer::counting();
  write_all(wc);
  EXPECT_EQ(wc.position(), vec.size());

  Bytes buf(vec.size() + 2, 0xEE);
  auto wb = cdr::Writer::into(buf.data(), vec.size());
  write_all(wb);
  EXPECT_EQ(wb.position(), vec.size());
  EXPECT_EQ(Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(vec.size())), vec);
  EXPECT_EQ(buf[vec.size()], 0xEE);

  Bytes small(vec.size(), 0xEE);
  auto ws = cdr::Writer::into(small.data(), vec.size() - 1);
  EXPECT_THROW(write_all(ws), cdr::Error);
  EXPECT_EQ(small.back(), 0xEE);
}
