#pragma once
/// @file tracked_frame.hpp
/// One tracker frame (head, left hand, right hand, each with a confidence) as a 9-D frame, with
/// the rule that says when the operator is not tracked (core/tracking_gap.hpp). The service and
/// `hrc collab record` both apply it, so a recorded take holds what the model saw.

#include <array>
#include <limits>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// A tracked point as a tracker sends it.
struct TrackedPosition {
  double x{0.0}, y{0.0}, z{0.0};
  double confidence{1.0};
};

/// The 9-D frame of head, left hand and right hand; all NaN (untracked) when a point is below
/// `min_confidence`, all zero (Kinect's "not tracked", as in MSRC-12) or not finite.
inline Vec9 frame_from_points(const std::array<TrackedPosition, 3>& points, double min_confidence) {
  Vec9 v;
  bool tracked = true;
  for (int k = 0; k < 3; ++k) {
    const auto& p = points[static_cast<std::size_t>(k)];
    v(3 * k) = p.x;
    v(3 * k + 1) = p.y;
    v(3 * k + 2) = p.z;
    tracked = tracked && p.confidence >= min_confidence && !(p.x == 0.0 && p.y == 0.0 && p.z == 0.0);
  }
  if (!tracked || !v.allFinite()) v.setConstant(std::numeric_limits<double>::quiet_NaN());
  return v;
}

}  // namespace hrc::collaboration
