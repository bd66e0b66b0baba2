#pragma once
/// @file hand_constraints.hpp
/// Hand-detection constraints on MediaPipe Pose landmarks that gate gesture classification
/// (Baptista et al. 2024, §3.1): hand above the chest midpoint, hand boxes not overlapping, no
/// face key point inside the hand box. Image coordinates: y grows downwards.

#include <array>

#include "hoi/hand_preprocess.hpp"

namespace hrc::vision {

/// Axis-aligned box in normalised image coordinates.
struct Box {
  float x0{0}, y0{0}, x1{0}, y1{0};
  [[nodiscard]] bool contains(float x, float y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
  [[nodiscard]] bool overlaps(const Box& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
};

struct ConstraintConfig {
  float box_ratio{0.5f};   ///< hand box side as a fraction of the shoulder width
  float chest_ratio{0.5f}; ///< chest midpoint between shoulder line (0) and hip line (1)
};

/// Outcome of the three constraints for one hand.
struct ConstraintResult {
  bool hand_level{false};   ///< hand centre above the chest midpoint
  bool hands_apart{false};  ///< left and right hand boxes do not overlap
  bool face_clear{false};   ///< no face landmark (pose 0..10) inside the hand box
  [[nodiscard]] bool ok() const { return hand_level && hands_apart && face_clear; }
};

/// Hand box from the pose landmarks of one hand (right: 16, 18, 20, 22; left: 15, 17, 19, 21).
[[nodiscard]] Box hand_box(const PoseLandmarks& pose, bool right, const ConstraintConfig& cfg = {});

/// Checks the constraints for the right (or left) hand.
[[nodiscard]] ConstraintResult check_constraints(const PoseLandmarks& pose, bool right, const ConstraintConfig& cfg = {});

}  // namespace hrc::vision
