#pragma once
/// @file hand_preprocess.hpp
/// Upstream preprocessing of MediaPipe sessions for grasped-object recognition
/// (lardemua/object-grasping-pattern-recognition, src/keypoints_preprocessing.py, re-implemented):
/// keep the hand whose 2-D centroid is nearer to the pose's right-hand landmarks (16, 18, 20, 22)
/// than to the left-hand ones (15, 17, 19, 21), the nearest such hand if several; subtract the
/// 21-point centroid; divide by the largest |coordinate|; map to [0, 1] with (p + 1) / 2.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "landmark_net.hpp"

namespace hrc::vision {

/// MediaPipe Pose: 33 landmarks (x, y, z), normalised image coordinates.
using PoseLandmarks = std::array<std::array<float, 3>, 33>;

/// One detected hand of a raw frame.
struct RawHand {
  std::string handedness;
  HandLandmarks image{};  ///< hand_landmarks (normalised image coordinates)
};

/// One raw MediaPipe frame (Pose + Hands).
struct RawFrame {
  std::vector<RawHand> hands;
  std::optional<PoseLandmarks> pose;
};

/// Index of the hand to classify (the operator's right hand), or nullopt.
[[nodiscard]] std::optional<std::size_t> select_right_hand(const RawFrame& frame);

/// Centroid removal, scaling by max |coord| and mapping to [0, 1].
[[nodiscard]] HandLandmarks normalise_hand(const HandLandmarks& hand);

/// select_right_hand + normalise_hand for every frame; frames without a selected hand are dropped.
[[nodiscard]] std::vector<HandLandmarks> preprocess_session(const std::vector<RawFrame>& frames);

/// Reads a raw session JSON. Throws std::runtime_error naming the file.
[[nodiscard]] std::vector<RawFrame> load_raw_session(const std::filesystem::path& file);

/// Reads a preprocessed JSON (list of {"points": 21 x [x, y, z]}). Throws std::runtime_error.
[[nodiscard]] std::vector<HandLandmarks> load_preprocessed(const std::filesystem::path& file);

}  // namespace hrc::vision
