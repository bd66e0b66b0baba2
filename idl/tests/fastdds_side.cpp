// Fast DDS side of the wire test. Compiled together with the fastddsgen sources with every IDL module
// renamed (hrc_x -> fastgen_hrc_x, see CMakeLists.txt): fastddsgen's classes have the same C++ names as
// ours, so without the rename the two type layers cannot be linked into one executable.
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <string>

#include "bench.h"
#include "benchPubSubTypes.h"
#include "collaboration.h"
#include "collaborationPubSubTypes.h"
#include "common.h"
#include "commonPubSubTypes.h"
#include "perception.h"
#include "perceptionPubSubTypes.h"
#include "planning.h"
#include "planningPubSubTypes.h"
#include "robot.h"
#include "robotPubSubTypes.h"
#include "system.h"
#include "systemPubSubTypes.h"
#include "hrc_idl/type_list.hpp"  // names only, no types
#include "wire_values.hpp"

namespace wire {
namespace {

template <class PubSub, class T>
FastResult run(T& obj, const std::vector<std::uint8_t>& ours) {
  PubSub type;
  FastResult res;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&obj)());
  if (type.serialize(&obj, &payload)) res.bytes.assign(payload.data, payload.data + payload.length);
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  res.key_defined = type.getKey(&obj, &handle, false);
  std::memcpy(res.key.data(), handle.value, 16);

  eprosima::fastrtps::rtps::SerializedPayload_t in(static_cast<std::uint32_t>(ours.size()));
  std::memcpy(in.data, ours.data(), ours.size());
  in.length = static_cast<std::uint32_t>(ours.size());
  T back;
  res.deserialized = type.deserialize(&in, &back);
  if (res.deserialized) {
    eprosima::fastrtps::rtps::SerializedPayload_t again(type.getSerializedSizeProvider(&back)());
    if (type.serialize(&back, &again)) res.reserialized.assign(again.data, again.data + again.length);
  }
  return res;
}

void fill_header(fastgen_hrc_common::msg::Header& h) {
  h.stamp().sec(kSec);
  h.stamp().nanosec(kNanosec);
  h.frame_id(std::string(kFrame).c_str());
  h.source(std::string(kSource).c_str());
}

template <class PubSub, class T>
bool reserialize(const std::vector<std::uint8_t>& ours, std::vector<std::uint8_t>& out,
                 std::array<std::uint8_t, 16>& key) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t in(static_cast<std::uint32_t>(ours.size()));
  std::memcpy(in.data, ours.data(), ours.size());
  in.length = static_cast<std::uint32_t>(ours.size());
  T obj;
  if (!type.deserialize(&in, &obj)) return false;
  eprosima::fastrtps::rtps::SerializedPayload_t again(type.getSerializedSizeProvider(&obj)());
  if (!type.serialize(&obj, &again)) return false;
  out.assign(again.data, again.data + again.length);
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  key.fill(0);
  if (type.getKey(&obj, &handle, false)) std::memcpy(key.data(), handle.value, 16);
  return true;
}

}  // namespace

bool fast_reserialize(std::string_view idl_name, const std::vector<std::uint8_t>& ours,
                      std::vector<std::uint8_t>& out, std::array<std::uint8_t, 16>& key) {
  // #NS is stringized before the module rename applies, so the names are the real IDL names.
#define HRC_FAST_ENTRY(T, NS, NAME, C) \
  if (idl_name == #NS "::" #NAME) return reserialize<::NS::NAME##PubSubType, ::NS::NAME>(ours, out, key);
  HRC_IDL_FOR_EACH_TOPIC_TYPE_EX(HRC_FAST_ENTRY)
#undef HRC_FAST_ENTRY
  return false;
}

FastResult fast_joint_state(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_robot::msg::JointState js;
  js.robot_id(kRobotId);
  fill_header(js.header());
  for (auto n : kJointNames) js.name().emplace_back(std::string(n).c_str());
  js.position(kPositions);
  js.velocity(kVelocities);
  return run<fastgen_hrc_robot::msg::JointStatePubSubType>(js, ours);
}

FastResult fast_occupancy(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_perception::msg::OccupancyStatus o;
  o.volume_id(kVolumeId);
  fill_header(o.header());
  o.occupied(true);
  o.point_count(12345);
  o.occupancy_ratio(0.75f);
  o.bounds().min().x(-1.0);
  o.bounds().max().z(2.5);
  return run<fastgen_hrc_perception::msg::OccupancyStatusPubSubType>(o, ours);
}

FastResult fast_heartbeat(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_system::msg::Heartbeat hb;
  for (std::size_t i = 0; i < 16; ++i) hb.service_id()[i] = service_id_byte(i);
  fill_header(hb.header());
  hb.name("gesture_filter");
  hb.state(fastgen_hrc_system::msg::SERVICE_DEGRADED);
  hb.seq(kSeq);
  hb.uptime_s(3600);
  hb.incarnation(kSeq * 3);
  hb.started_ns(-1234567890123456789LL);
  hb.pid(4711);
  hb.host("cell-pc");
  return run<fastgen_hrc_system::msg::HeartbeatPubSubType>(hb, ours);
}

FastResult fast_hand_landmarks(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_perception::msg::HandLandmarks hl;
  fill_header(hl.header());
  hl.handedness(fastgen_hrc_perception::msg::HANDEDNESS_RIGHT);
  hl.score(0.875f);
  for (std::size_t i = 0; i < 21; ++i) {
    hl.landmarks()[i].x(landmark(i, 0));
    hl.landmarks()[i].y(landmark(i, 1));
    hl.landmarks()[i].z(landmark(i, 2));
    hl.landmarks()[i].visibility(landmark(i, 3));
  }
  return run<fastgen_hrc_perception::msg::HandLandmarksPubSubType>(hl, ours);
}

FastResult fast_finger_angles(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_perception::msg::FingerJointAngles fa;
  fill_header(fa.header());
  fa.handedness(fastgen_hrc_perception::msg::HANDEDNESS_LEFT);
  for (std::size_t f = 0; f < 5; ++f)
    for (std::size_t j = 0; j < 3; ++j) fa.angles_rad()[f][j] = angle(f, j);
  return run<fastgen_hrc_perception::msg::FingerJointAnglesPubSubType>(fa, ours);
}

FastResult fast_blob(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_bench::msg::Blob b;
  b.seq(kSeq);
  b.send_time_ns(kSendTime);
  b.payload().resize(kPayload);
  for (std::size_t i = 0; i < kPayload; ++i) b.payload()[i] = payload_byte(i);
  return run<fastgen_hrc_bench::msg::BlobPubSubType>(b, ours);
}

FastResult fast_plan_result(const std::vector<std::uint8_t>& ours) {
  fastgen_hrc_planning::msg::PlanResult pr;
  fill_header(pr.header());
  pr.reply().request_id(kSeq);
  for (std::size_t i = 0; i < 16; ++i) pr.reply().client_id()[i] = service_id_byte(i);
  pr.reply().status(fastgen_hrc_system::msg::CALL_TIMEOUT);
  pr.reply().message("planner timed out");
  pr.status(fastgen_hrc_planning::msg::PLAN_TIMEOUT);
  pr.planning_time_s(1.5);
  pr.actions().resize(2);
  pr.actions()[1].name("place");
  pr.actions()[1].robot_id(kRobotId);
  pr.actions()[1].target().orientation().w(1.0);
  pr.actions()[1].joint_goal(kPositions);
  pr.trajectory().robot_id(kRobotId);
  for (auto n : kJointNames) pr.trajectory().joint_names().emplace_back(std::string(n).c_str());
  pr.trajectory().points().resize(3);
  pr.trajectory().points()[2].positions(kPositions);
  pr.trajectory().points()[2].time_from_start().sec(2);
  return run<fastgen_hrc_planning::msg::PlanResultPubSubType>(pr, ours);
}

}  // namespace wire
