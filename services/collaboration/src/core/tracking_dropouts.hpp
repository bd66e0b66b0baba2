#pragma once
/// @file tracking_dropouts.hpp
/// Synthetic tracking loss for evaluation: bursts of untracked frames (all coordinates NaN, as the
/// model receives them from a tracker that lost the operator; core/tracking_gap.hpp). Seeded.

#include <cstdint>

#include "core/motion_clip.hpp"
#include "core/tracking_gap.hpp"

namespace hrc::collaboration {

struct DropoutConfig {
  double fraction{0.0};  ///< expected share of the clip's frames lost, [0, 0.5]
  double min_s{0.1};     ///< burst length, uniform in [min_s, max_s], 0 < min_s <= max_s <= 10
  double max_s{1.0};
  std::uint64_t seed{1};
};

Status validate(const DropoutConfig& cfg);

/// Marks bursts of frames as untracked; returns how many frames were marked. The first and the
/// last frame stay tracked, so a clip always starts and ends with a known pose.
Result<std::size_t> inject_dropouts(MotionClip& clip, const DropoutConfig& cfg);

/// Replaces the untracked frames of a recorded clip as the live model treats them: Bridge
/// interpolates linearly in time between the tracked frames on both sides (what the model's
/// resampler does when tracking returns; before the first / after the last tracked frame, the
/// nearest one), Hold repeats the last tracked frame (the first tracked one before it), Raw leaves
/// them. For offline evaluations that do not run the live model (eval-msrc12). Returns how many
/// frames were replaced; a clip without any tracked frame is left as it is.
std::size_t fill_untracked(MotionClip& clip, GapPolicy policy);

}  // namespace hrc::collaboration
