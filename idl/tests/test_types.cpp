// Generated type support: round trips of every IDL struct, exact bytes, bounds, keys, and robustness
// against truncated and corrupted input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hrc/comm/detail/type_ops.hpp"
#include "hrc/comm/type_support.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"

namespace cdr = hrc::comm::cdr;
using hrc::comm::from_cdr;
using hrc::comm::key_hash;
using hrc::comm::to_cdr;
using hrc::comm::TypeSupport;
using hrc::idl::testing::make_sample;
using hrc::idl::testing::SampleShape;
using Bytes = std::vector<std::uint8_t>;

namespace {

constexpr SampleShape kShapes[] = {SampleShape::Empty, SampleShape::Typical, SampleShape::MaxBound};

const char* shape_name(SampleShape s) {
  switch (s) {
    case SampleShape::Empty: return "Empty";
    case SampleShape::Typical: return "Typical";
    case SampleShape::MaxBound: return "MaxBound";
  }
  return "?";
}

template <class T>
Bytes to_cdr_be(const T& v) {
  Bytes out;
  cdr::write_encapsulation(out, cdr::Endian::Big);
  cdr::Writer w(out, cdr::Endian::Big);
  TypeSupport<T>::serialize(v, w);
  return out;
}

template <class T>
void check_round_trip() {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  for (SampleShape shape : kShapes) {
    SCOPED_TRACE(shape_name(shape));
    const T sample = make_sample<T>(shape);
    EXPECT_EQ(TypeSupport<T>::validate(sample), std::nullopt);
    const Bytes le = to_cdr(sample);
    ASSERT_GE(le.size(), 4u);
    EXPECT_EQ(Bytes(le.begin(), le.begin() + 4), (Bytes{0x00, 0x01, 0x00, 0x00}));
    EXPECT_EQ(from_cdr<T>(le), sample);
    const Bytes be = to_cdr_be(sample);
    EXPECT_EQ(be.size(), le.size());
    EXPECT_EQ(from_cdr<T>(be), sample);
    // Trailing alignment padding (as Cyclone appends, announced in the option bytes) is ignored.
    Bytes padded = le;
    padded.insert(padded.end(), 3, 0);
    padded[3] = 3;
    EXPECT_EQ(from_cdr<T>(padded), sample);
  }
  EXPECT_EQ(make_sample<T>(SampleShape::Empty), T{});
}

/// Every strict prefix of a serialized sample is rejected with cdr::Error; random bit flips never crash
/// and never throw anything but cdr::Error.
template <class T>
void check_malformed(std::mt19937& rng) {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  for (SampleShape shape : {SampleShape::Typical, SampleShape::MaxBound}) {
    const Bytes good = to_cdr(make_sample<T>(shape));
    const std::size_t step = good.size() > 4096 ? good.size() / 512 : 1;
    for (std::size_t n = 0; n < good.size(); n += step) {
      EXPECT_THROW(from_cdr<T>(good.data(), n), cdr::Error) << "prefix of " << n << " bytes";
    }
    for (int k = 0; k < 200; ++k) {
      Bytes bad = good;
      std::uniform_int_distribution<std::size_t> at(4, bad.size() - 1);
      const int flips = 1 + k % 3;
      for (int f = 0; f < flips; ++f) bad[at(rng)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      if (k % 5 == 0) bad.resize(at(rng));
      try {
        (void)from_cdr<T>(bad);
      } catch (const cdr::Error&) {
      } catch (const std::exception& e) {
        ADD_FAILURE() << "unexpected exception: " << e.what();
      }
    }
  }
}

}  // namespace

TEST(IdlTypes, RoundTripEveryTypeInEveryShape) {
#define HRC_CHECK_ROUND_TRIP(T) check_round_trip<T>();
  HRC_IDL_FOR_EACH_TYPE(HRC_CHECK_ROUND_TRIP)
#undef HRC_CHECK_ROUND_TRIP
}

// What backends use to serialize without a vector: the size pass and the fixed-buffer pass agree
// with serialize() byte for byte, and a buffer one byte short is refused.
template <class T>
void check_size_and_buffer_passes() {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  const auto& ops = hrc::comm::detail::type_ops<T>();
  for (SampleShape shape : kShapes) {
    const T sample = make_sample<T>(shape);
    Bytes expected;
    ops.serialize(&sample, expected);
    EXPECT_EQ(ops.serialized_size(&sample), expected.size()) << shape_name(shape);
    Bytes buf(expected.size());
    EXPECT_EQ(ops.serialize_into(&sample, buf.data(), buf.size()), expected.size());
    EXPECT_EQ(buf, expected) << shape_name(shape);
    EXPECT_THROW(ops.serialize_into(&sample, buf.data(), buf.size() - 1), cdr::Error) << shape_name(shape);
  }
}

TEST(IdlTypes, SizePassAndBufferPassMatchSerialize) {
#define HRC_CHECK_PASSES(T) check_size_and_buffer_passes<T>();
  HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_CHECK_PASSES)
#undef HRC_CHECK_PASSES
}

TEST(IdlTypes, MalformedInputIsRejectedNotCrashing) {
  std::mt19937 rng(20240611);
#define HRC_CHECK_MALFORMED(T) check_malformed<T>(rng);
  HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_CHECK_MALFORMED)
#undef HRC_CHECK_MALFORMED
}

TEST(IdlTypes, TypicalSamplesAreNotTrivial) {
#define HRC_CHECK_NONTRIVIAL(T) \
  EXPECT_NE(make_sample<T>(SampleShape::Typical), T{}) << TypeSupport<T>::idl_name;
  HRC_IDL_FOR_EACH_TYPE(HRC_CHECK_NONTRIVIAL)
#undef HRC_CHECK_NONTRIVIAL
}

TEST(IdlTypes, TopicTypesAreASubsetWithRos2Names) {
  std::vector<std::string> names;
#define HRC_COLLECT(T) names.emplace_back(TypeSupport<T>::dds_type_name);
  HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_COLLECT)
#undef HRC_COLLECT
  EXPECT_GE(names.size(), 30u);
  for (const auto& n : names) EXPECT_NE(n.find("::msg::dds_::"), std::string::npos) << n;
  EXPECT_EQ(TypeSupport<hrc_perception::msg::MotionFrame>::dds_type_name,
            "hrc_perception::msg::dds_::MotionFrame_");
  EXPECT_EQ(TypeSupport<hrc_perception::msg::MotionFrame>::idl_name, "hrc_perception::msg::MotionFrame");
}

TEST(IdlTypes, HeaderExactBytes) {
  hrc_common::msg::Header h;
  h.stamp.sec = 1;
  h.stamp.nanosec = 2;
  h.frame_id = "map";
  EXPECT_EQ(to_cdr(h), (Bytes{0x00, 0x01, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,
                              0x04, 0x00, 0x00, 0x00, 'm', 'a', 'p', 0x00,    // frame_id
                              0x01, 0x00, 0x00, 0x00, 0x00}));                // source ""
}

TEST(IdlTypes, NestedStructAlignmentExactBytes) {
  // PoseStamped: Header (ends at an odd offset) then Pose (doubles align to 8 relative to the origin).
  hrc_common::msg::PoseStamped p;
  p.header.frame_id = "ab";  // header = 8 + 7 + (1 pad) + 5 = 21 bytes
  p.pose.position.x = 1.0;
  const Bytes b = to_cdr(p);
  ASSERT_EQ(b.size(), 4u + 24u + 7u * 8u);
  const Bytes expected_head{0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 0x03, 0, 0, 0, 'a', 'b', 0, 0,
                            0x01, 0, 0, 0, 0, 0, 0, 0,                  // source "" + 3 padding to 8
                            0, 0, 0, 0, 0, 0, 0xF0, 0x3F};              // position.x = 1.0
  EXPECT_EQ(Bytes(b.begin(), b.begin() + static_cast<long>(expected_head.size())), expected_head);
}

TEST(IdlTypes, SequencesArraysAndEnumsExactBytes) {
  hrc_robot::msg::JointState js;
  js.robot_id = 7;
  js.name = {"j1"};
  js.position = {0.5};
  const Bytes b = to_cdr(js);
  const Bytes expected{0x00, 0x01, 0x00, 0x00,
                       0x07, 0, 0, 0,                                   // robot_id
                       0, 0, 0, 0, 0, 0, 0, 0,                          // stamp
                       0x01, 0, 0, 0, 0, 0, 0, 0, 0x01, 0, 0, 0, 0,     // frame_id "", pad, source ""
                       0, 0, 0,                                         // pad
                       0x01, 0, 0, 0, 0x03, 0, 0, 0, 'j', '1', 0,       // name = ["j1"]
                       0,                                               // pad
                       0x01, 0, 0, 0, 0, 0, 0, 0,                       // position length 1 + pad to 8
                       0, 0, 0, 0, 0, 0, 0xE0, 0x3F,                    // 0.5
                       0, 0, 0, 0, 0, 0, 0, 0};                         // velocity, effort: length 0
  EXPECT_EQ(b, expected);

  hrc_system::msg::Heartbeat hb;
  for (std::uint8_t i = 0; i < 16; ++i) hb.service_id[i] = i;
  hb.state = hrc_system::msg::ServiceState::SERVICE_ACTIVE;
  const Bytes hbb = to_cdr(hb);
  EXPECT_EQ(Bytes(hbb.begin() + 4, hbb.begin() + 20), (Bytes{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15}));
}

TEST(IdlTypes, ValidateReportsFirstBoundViolationWithPath) {
  hrc_common::msg::Header h;
  h.frame_id.assign(65, 'x');
  EXPECT_EQ(TypeSupport<hrc_common::msg::Header>::validate(h), "frame_id: length 65 exceeds bound 64");
  hrc_common::msg::PoseStamped ps;
  ps.header.source.assign(70, 's');
  EXPECT_EQ(TypeSupport<hrc_common::msg::PoseStamped>::validate(ps), "header.source: length 70 exceeds bound 64");
  hrc_robot::msg::JointState js;
  js.position.resize(17);
  EXPECT_EQ(TypeSupport<hrc_robot::msg::JointState>::validate(js), "position: length 17 exceeds bound 16");
  hrc_planning::msg::JointTrajectory jt;
  jt.points.resize(2);
  jt.points[1].velocities.resize(20);
  EXPECT_EQ(TypeSupport<hrc_planning::msg::JointTrajectory>::validate(jt),
            "points[1].velocities: length 20 exceeds bound 16");
  hrc_robot::msg::JointState names;
  names.name = {"ok", std::string(33, 'n')};
  EXPECT_EQ(TypeSupport<hrc_robot::msg::JointState>::validate(names), "name[1]: length 33 exceeds bound 32");
  hrc_robot::msg::RobotStatus rs;
  rs.mode = static_cast<hrc_robot::msg::RobotMode>(99);
  EXPECT_EQ(TypeSupport<hrc_robot::msg::RobotStatus>::validate(rs), "mode: unknown enumerator 99");
}

TEST(IdlTypes, SerializeRefusesBoundViolations) {
  hrc_robot::msg::JointState js;
  js.effort.resize(17);
  EXPECT_THROW(to_cdr(js), cdr::Error);
  hrc_common::msg::Header h;
  h.frame_id.assign(65, 'x');
  EXPECT_THROW(to_cdr(h), cdr::Error);
}

TEST(IdlTypes, DeserializeRejectsBoundViolationsAndUnknownEnumerators) {
  // A JointState whose `position` has 17 elements, written by hand.
  Bytes b;
  cdr::write_encapsulation(b, cdr::Endian::Little);
  {
    cdr::Writer w(b);
    w.write(std::int32_t{1});
    TypeSupport<hrc_common::msg::Header>::serialize({}, w);
    w.write_length(0);
    w.write_length(17);
    for (int i = 0; i < 17; ++i) w.write(0.0);
    w.write_length(0);
    w.write_length(0);
  }
  try {
    (void)from_cdr<hrc_robot::msg::JointState>(b);
    ADD_FAILURE() << "no exception";
  } catch (const cdr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("hrc_robot::msg::JointState.position"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("length 17 exceeds bound 16"), std::string::npos) << e.what();
  }
  // A Header whose frame_id has 65 characters.
  Bytes h;
  cdr::write_encapsulation(h, cdr::Endian::Little);
  {
    cdr::Writer w(h);
    w.write(std::int32_t{0});
    w.write(std::uint32_t{0});
    w.write_string(std::string(65, 'f'));
    w.write_string("");
  }
  EXPECT_THROW(from_cdr<hrc_common::msg::Header>(h), cdr::Error);
  // RobotStatus with mode = 99.
  hrc_robot::msg::RobotStatus rs;
  Bytes r = to_cdr(rs);
  // mode follows robot_id (4) + Header "" "" (8 + 5 + 3 pad + 5) -> offset 4 + 25 -> aligned 28.
  const std::size_t mode_at = 4 + 28;
  ASSERT_EQ(r[mode_at], 0);
  r[mode_at] = 99;
  try {
    (void)from_cdr<hrc_robot::msg::RobotStatus>(r);
    ADD_FAILURE() << "no exception";
  } catch (const cdr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown enumerator 99"), std::string::npos) << e.what();
  }
}

TEST(IdlTypes, KeyHashIsBigEndianKeyZeroPadded) {
  hrc_perception::msg::OccupancyStatus occ;
  occ.volume_id = 1;
  occ.occupied = true;
  const std::array<std::uint8_t, 16> one{0x00, 0x00, 0x00, 0x01};
  EXPECT_EQ(key_hash(occ), one);  // Fast DDS keyhash rule: 00000001 00..
  EXPECT_TRUE(TypeSupport<hrc_perception::msg::OccupancyStatus>::keyed);
  EXPECT_EQ(TypeSupport<hrc_perception::msg::OccupancyStatus>::max_key_size, 4u);

  hrc_robot::msg::JointState js;
  js.robot_id = 0x01020304;
  const std::array<std::uint8_t, 16> robot{0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(key_hash(js), robot);

  hrc_system::msg::Heartbeat hb;
  for (std::uint8_t i = 0; i < 16; ++i) hb.service_id[i] = static_cast<std::uint8_t>(0xA0 + i);
  std::array<std::uint8_t, 16> sid{};
  for (std::uint8_t i = 0; i < 16; ++i) sid[i] = static_cast<std::uint8_t>(0xA0 + i);
  EXPECT_EQ(key_hash(hb), sid);
  EXPECT_EQ(TypeSupport<hrc_system::msg::Heartbeat>::max_key_size, 16u);

  // Keyless: all zero, whatever the content.
  EXPECT_FALSE(TypeSupport<hrc_bench::msg::Blob>::keyed);
  EXPECT_EQ(key_hash(make_sample<hrc_bench::msg::Blob>(SampleShape::Typical)), (std::array<std::uint8_t, 16>{}));
}

TEST(IdlTypes, KeyHashDependsOnlyOnKey) {
  auto a = make_sample<hrc_robot::msg::RobotStatus>(SampleShape::Typical);
  auto b = make_sample<hrc_robot::msg::RobotStatus>(SampleShape::MaxBound);
  b.robot_id = a.robot_id;
  EXPECT_EQ(key_hash(a), key_hash(b));
  b.robot_id = a.robot_id + 1;
  EXPECT_NE(key_hash(a), key_hash(b));
}

TEST(IdlTypes, MaxBoundSamplesHitTheBounds) {
  const auto pc = make_sample<hrc_perception::msg::PointCloud>(SampleShape::MaxBound);
  EXPECT_EQ(pc.xyz.size(), 196608u);
  const auto blob = make_sample<hrc_bench::msg::Blob>(SampleShape::MaxBound);
  EXPECT_EQ(blob.payload.size(), 1000u);
  const auto h = make_sample<hrc_common::msg::Header>(SampleShape::MaxBound);
  EXPECT_EQ(h.frame_id.size(), 64u);
  EXPECT_NE(h.frame_id.find("\xE2\x9C\x93"), std::string::npos);  // ✓
  const auto imu = make_sample<hrc_perception::msg::ImuSample>(SampleShape::MaxBound);
  bool has_max = false, has_negzero = false;
  for (double d : imu.orientation_covariance) {
    has_max |= d == std::numeric_limits<double>::max();
    has_negzero |= d == 0.0 && std::signbit(d);
  }
  EXPECT_TRUE(has_max);
  EXPECT_TRUE(has_negzero);
}

TEST(IdlTypes, EnumToString) {
  EXPECT_EQ(hrc_perception::msg::to_string(hrc_perception::msg::ContactPrimitiveKind::CONTACT_TWIST), "CONTACT_TWIST");
  EXPECT_EQ(hrc_perception::msg::to_string(static_cast<hrc_perception::msg::ContactPrimitiveKind>(42)), "<invalid>");
}
