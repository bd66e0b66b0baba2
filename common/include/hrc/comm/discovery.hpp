#pragma once
/// @file discovery.hpp
/// Which topics exist in the domain, with their type names and endpoint counts (what `hrc-topic list` shows).
/// Vendor-neutral: the implementation reads Cyclone DDS's builtin topics, which also report Fast DDS
/// endpoints (SEDP interop), so the answer does not depend on the vendors the services use.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hrc/comm/participant_config.hpp"
#include "hrc/comm/result.hpp"

namespace hrc::comm {

class Participant;

/// One (topic name, type name) pair seen in the domain.
struct TopicInfo {
  std::string name;       ///< full DDS name, e.g. "rt/hrc/robot/joint_states"
  std::string type_name;  ///< registered type name, e.g. "hrc_robot::msg::dds_::JointState_"
  std::int32_t writers{0};
  std::int32_t readers{0};

  bool operator==(const TopicInfo&) const = default;
};

/// Called with the topics seen so far; returning true ends discovery early.
using DiscoveryDone = std::function<bool(const std::vector<TopicInfo>&)>;

/// Joins `config`'s domain (its domain id and profile; the vendor field is ignored) with a discovery-only
/// participant for `duration` (or until `done` returns true) and returns the live endpoints grouped by
/// topic and type, sorted by name. Endpoints that disappear within the window are not counted.
/// Unavailable when the participant cannot be created.
Result<std::vector<TopicInfo>> discover_topics(const ParticipantConfig& config, std::chrono::milliseconds duration,
                                               const DiscoveryDone& done = {});

/// The same, for a process that already has `participant` and will use it afterwards. On Cyclone DDS the
/// discovery runs on that participant: a second Cyclone participant of the same process must not join
/// while a Fast DDS peer's endpoints are being fetched (Cyclone 0.10 then marks one of the two as already
/// in sync, and if the other leaves first, the process never learns the Fast endpoints; DDS-INTEROP
/// defects in docs/dds-interop.md). On Fast DDS it runs on a discovery-only Cyclone participant, as above.
Result<std::vector<TopicInfo>> discover_topics(const Participant& participant, std::chrono::milliseconds duration,
                                               const DiscoveryDone& done = {});

}  // namespace hrc::comm
