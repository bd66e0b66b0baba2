// Independent wire check: the same values filled into our generated structs and into fastddsgen's classes
// must give identical bytes through Fast DDS's own PubSubType (Fast CDR 1.0, DDS_CDR, little endian), the
// same key hash as Fast DDS's getKey, and Fast DDS must read our bytes back to the same bytes.
#include <gtest/gtest.h>

#include <string>

#include "hrc/comm/type_support.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"
#include "wire_values.hpp"

using hrc::comm::key_hash;
using hrc::comm::to_cdr;
using hrc::comm::TypeSupport;
using Bytes = std::vector<std::uint8_t>;

namespace {

void fill_header(hrc_common::msg::Header& h) {
  h.stamp.sec = wire::kSec;
  h.stamp.nanosec = wire::kNanosec;
  h.frame_id = wire::kFrame;
  h.source = wire::kSource;
}

template <class T>
void expect_same(const T& ours, const wire::FastResult& fast) {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  const Bytes bytes = to_cdr(ours);
  EXPECT_EQ(bytes, fast.bytes);
  EXPECT_EQ(fast.key_defined, TypeSupport<T>::keyed);
  if (TypeSupport<T>::keyed) {
    EXPECT_EQ(key_hash(ours), fast.key);
  }
  EXPECT_TRUE(fast.deserialized);
  EXPECT_EQ(fast.reserialized, bytes);
}

std::vector<std::string> joint_names() { return {wire::kJointNames.begin(), wire::kJointNames.end()}; }

}  // namespace

TEST(FastDdsWire, JointStateKeyedStringsAndSequences) {
  hrc_robot::msg::JointState js;
  js.robot_id = wire::kRobotId;
  fill_header(js.header);
  js.name = joint_names();
  js.position = wire::kPositions;
  js.velocity = wire::kVelocities;
  const Bytes bytes = to_cdr(js);
  expect_same(js, wire::fast_joint_state(bytes));
  // The DDS-INTEROP.md §1.4 rule, checked against Fast DDS itself: int32 key 1 -> 00000001 00..
  const std::array<std::uint8_t, 16> one{0, 0, 0, 1};
  EXPECT_EQ(wire::fast_joint_state(bytes).key, one);
}

TEST(FastDdsWire, OccupancyStatusNegativeKey) {
  hrc_perception::msg::OccupancyStatus o;
  o.volume_id = wire::kVolumeId;
  fill_header(o.header);
  o.occupied = true;
  o.point_count = 12345;
  o.occupancy_ratio = 0.75f;
  o.bounds.min.x = -1.0;
  o.bounds.max.z = 2.5;
  expect_same(o, wire::fast_occupancy(to_cdr(o)));
}

TEST(FastDdsWire, HeartbeatOctetArrayKey) {
  hrc_system::msg::Heartbeat hb;
  for (std::size_t i = 0; i < 16; ++i) hb.service_id[i] = wire::service_id_byte(i);
  fill_header(hb.header);
  hb.name = "gesture_filter";
  hb.state = hrc_system::msg::ServiceState::SERVICE_DEGRADED;
  hb.seq = wire::kSeq;
  hb.uptime_s = 3600;
  hb.incarnation = wire::kSeq * 3;
  hb.started_ns = -1234567890123456789LL;
  hb.pid = 4711;
  hb.host = "cell-pc";
  expect_same(hb, wire::fast_heartbeat(to_cdr(hb)));
}

TEST(FastDdsWire, HandLandmarksArrayOfStructs) {
  hrc_perception::msg::HandLandmarks hl;
  fill_header(hl.header);
  hl.handedness = hrc_perception::msg::Handedness::HANDEDNESS_RIGHT;
  hl.score = 0.875f;
  for (std::size_t i = 0; i < 21; ++i)
    hl.landmarks[i] = {wire::landmark(i, 0), wire::landmark(i, 1), wire::landmark(i, 2), wire::landmark(i, 3)};
  expect_same(hl, wire::fast_hand_landmarks(to_cdr(hl)));
}

TEST(FastDdsWire, FingerJointAnglesTwoDimensionalArray) {
  hrc_perception::msg::FingerJointAngles fa;
  fill_header(fa.header);
  fa.handedness = hrc_perception::msg::Handedness::HANDEDNESS_LEFT;
  for (std::size_t f = 0; f < 5; ++f)
    for (std::size_t j = 0; j < 3; ++j) fa.angles_rad[f][j] = wire::angle(f, j);
  expect_same(fa, wire::fast_finger_angles(to_cdr(fa)));
}

TEST(FastDdsWire, BlobOddPayload) {
  hrc_bench::msg::Blob b;
  b.seq = wire::kSeq;
  b.send_time_ns = wire::kSendTime;
  b.payload.resize(wire::kPayload);
  for (std::size_t i = 0; i < wire::kPayload; ++i) b.payload[i] = wire::payload_byte(i);
  expect_same(b, wire::fast_blob(to_cdr(b)));
}

TEST(FastDdsWire, PlanResultDeepNesting) {
  hrc_planning::msg::PlanResult pr;
  fill_header(pr.header);
  pr.reply.request_id = wire::kSeq;
  for (std::size_t i = 0; i < 16; ++i) pr.reply.client_id[i] = wire::service_id_byte(i);
  pr.reply.status = hrc_system::msg::CallStatus::CALL_TIMEOUT;
  pr.reply.message = "planner timed out";
  pr.status = hrc_planning::msg::PlanStatus::PLAN_TIMEOUT;
  pr.planning_time_s = 1.5;
  pr.actions.resize(2);
  pr.actions[1].name = "place";
  pr.actions[1].robot_id = wire::kRobotId;
  pr.actions[1].target.orientation.w = 1.0;
  pr.actions[1].joint_goal = wire::kPositions;
  pr.trajectory.robot_id = wire::kRobotId;
  pr.trajectory.joint_names = joint_names();
  pr.trajectory.points.resize(3);
  pr.trajectory.points[2].positions = wire::kPositions;
  pr.trajectory.points[2].time_from_start.sec = 2;
  expect_same(pr, wire::fast_plan_result(to_cdr(pr)));
}

namespace {

template <class T>
void check_fast_reads_ours() {
  using hrc::idl::testing::SampleShape;
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  for (auto shape : {SampleShape::Empty, SampleShape::Typical, SampleShape::MaxBound}) {
    SCOPED_TRACE(static_cast<int>(shape));
    const T sample = hrc::idl::testing::make_sample<T>(shape);
    const Bytes ours = to_cdr(sample);
    Bytes back;
    std::array<std::uint8_t, 16> key{};
    ASSERT_TRUE(wire::fast_reserialize(TypeSupport<T>::idl_name, ours, back, key));
    EXPECT_EQ(back, ours);
    EXPECT_EQ(key, key_hash(sample));
  }
}

}  // namespace

TEST(FastDdsWire, FastDdsReadsEveryTopicTypeInEveryShape) {
#define HRC_CHECK_FAST(T, NS, NAME, C) check_fast_reads_ours<T>();
  HRC_IDL_FOR_EACH_TOPIC_TYPE_EX(HRC_CHECK_FAST)
#undef HRC_CHECK_FAST
}
