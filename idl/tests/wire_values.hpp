// Values shared by both sides of the Fast DDS wire test (test_fastdds_wire.cpp fills our structs,
// fastdds_side.cpp fills the fastddsgen classes). Plain constants only: no IDL types here.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

namespace wire {

inline constexpr std::int32_t kSec = 1718000000;
inline constexpr std::uint32_t kNanosec = 123456789;
inline constexpr std::string_view kFrame = "base_link";
inline constexpr std::string_view kSource = "Grüße ✓ 東京";
inline constexpr std::int32_t kRobotId = 1;
inline constexpr std::int32_t kVolumeId = -77;
inline const std::vector<std::string_view> kJointNames{"shoulder", "", "elbow_joint_with_a_long_name_32c"};
inline const std::vector<double> kPositions{0.5, -0.0, std::numeric_limits<double>::max(),
                                            std::numeric_limits<double>::denorm_min()};
inline const std::vector<double> kVelocities{1e-300};
inline constexpr std::uint64_t kSeq = 0xFEDCBA9876543210ULL;
inline constexpr std::int64_t kSendTime = -42;
inline constexpr std::size_t kPayload = 1001;  // odd length: exercises no trailing padding
inline std::uint8_t payload_byte(std::size_t i) { return static_cast<std::uint8_t>(i * 31 + 7); }
inline std::uint8_t service_id_byte(std::size_t i) { return static_cast<std::uint8_t>(0xF0 - i * 3); }
inline float landmark(std::size_t i, int c) { return static_cast<float>(i) * 0.25f + static_cast<float>(c); }
inline float angle(std::size_t f, std::size_t j) { return static_cast<float>(f) * 10.0f + static_cast<float>(j); }

/// Fast DDS's view of one sample: what its PubSubType serializes from the fastddsgen object, its key hash,
/// and what it re-serializes after deserializing our bytes.
struct FastResult {
  std::vector<std::uint8_t> bytes;
  std::array<std::uint8_t, 16> key{};
  bool key_defined = false;
  std::vector<std::uint8_t> reserialized;
  bool deserialized = false;
};

FastResult fast_joint_state(const std::vector<std::uint8_t>& ours);
FastResult fast_occupancy(const std::vector<std::uint8_t>& ours);
FastResult fast_heartbeat(const std::vector<std::uint8_t>& ours);
FastResult fast_hand_landmarks(const std::vector<std::uint8_t>& ours);
FastResult fast_finger_angles(const std::vector<std::uint8_t>& ours);
FastResult fast_blob(const std::vector<std::uint8_t>& ours);
FastResult fast_plan_result(const std::vector<std::uint8_t>& ours);

/// Fast DDS deserializes `ours` as the topic type named `idl_name` (TypeSupport<T>::idl_name) with its
/// PubSubType and serializes it again into `out`; `key` is its getKey. False if the name is unknown or
/// Fast DDS rejects the bytes.
bool fast_reserialize(std::string_view idl_name, const std::vector<std::uint8_t>& ours,
                      std::vector<std::uint8_t>& out, std::array<std::uint8_t, 16>& key);

}  // namespace wire
