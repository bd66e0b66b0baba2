#pragma once
/// @file motion_clip.hpp
/// Human Motion Clip: a sequence of 9-D motion frames (head, left hand, right hand) with timestamps.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "core/result.hpp"

namespace hrc::collaboration {

/// 9-D human state [head xyz, left hand xyz, right hand xyz] in metres.
using Vec9 = Eigen::Matrix<double, 9, 1>;
/// A point of a PCA-projected curve.
using Vec2 = Eigen::Vector2d;

/// One tracked sample: time in seconds and the 9-D state.
struct MotionFrame {
  double t{0.0};
  Vec9 v{Vec9::Zero()};
};

/// Default recording rate of GhostAR clips (Oculus tracking).
inline constexpr double kDefaultClipRateHz = 90.0;

/// A recorded human motion clip, sampled uniformly at rate_hz after resample().
struct MotionClip {
  double rate_hz{kDefaultClipRateHz};  ///< nominal sampling rate of frames
  std::vector<MotionFrame> frames;     ///< strictly increasing timestamps

  std::size_t size() const { return frames.size(); }
  bool empty() const { return frames.empty(); }
  /// Time span between the first and the last frame (0 for fewer than 2 frames).
  double duration() const { return frames.size() < 2 ? 0.0 : frames.back().t - frames.front().t; }
  /// Index of the frame nearest to time t (clamped to the clip).
  std::size_t index_at(double t) const;
};

/// Checks that timestamps are finite and strictly increasing and values finite.
Status validate(const MotionClip& clip);

/// Linear interpolation of the clip at time t (clamped at both ends). Clip must be non-empty.
Vec9 sample_at(const MotionClip& clip, double t);

/// Resamples a clip recorded at any (possibly irregular) rate to a uniform rate_hz.
/// Untracked frames (non-finite coordinates, core/tracking_gap.hpp) are kept: an output frame next to
/// one is untracked too. Times must be finite and increasing.
Result<MotionClip> resample(const MotionClip& clip, double rate_hz);

/// Keeps frames [begin, end) (indices); timestamps are kept.
Result<MotionClip> trim(const MotionClip& clip, std::size_t begin, std::size_t end);

/// Appends a new recording that starts from the clip's last pose.
/// The extension's timestamps are shifted to follow the clip; its position offset to the last
/// pose is removed with a linear cross-fade over blend_s seconds so the clip stays continuous.
Result<MotionClip> extend(const MotionClip& clip, const MotionClip& extension, double blend_s = 0.2);

/// Converts a frame vector to a matrix with one column per frame (9 x n).
Eigen::Matrix<double, 9, Eigen::Dynamic> to_matrix(const MotionClip& clip, std::size_t begin,
                                                   std::size_t end);

}  // namespace hrc::collaboration
