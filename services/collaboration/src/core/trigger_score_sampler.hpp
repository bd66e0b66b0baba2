#pragma once
/// @file trigger_score_sampler.hpp
/// Thins a robot's per-frame trigger scores (CollaborationModel::trigger_score) to a display rate.
/// Each sample is the lowest score since the previous one, so that a dip below the level between
/// two samples (the firing itself, or a near miss) is never lost.

#include <optional>

#include "core/collaboration_model.hpp"

namespace hrc::collaboration {

class TriggerScoreSampler {
 public:
  /// At most rate_hz samples per second of frame time; rate_hz > 0.
  explicit TriggerScoreSampler(double rate_hz) : period_s_(1.0 / rate_hz) {}

  /// The score after the frame at time t (nullopt: no Trigger group awaited). Returns the sample
  /// that is due: the window's lowest score once a period has passed since the last sample, or at
  /// once the window of a group that is no longer awaited (it fired, or the robot moved on).
  std::optional<TriggerScore> add(double t, const std::optional<TriggerScore>& score);
  /// Forgets the window and the last sample's time (a new run).
  void reset();

 private:
  double period_s_;
  std::optional<TriggerScore> window_;  // lowest score of the frames since the last sample
  std::optional<double> window_start_;  // frame time of the window's first frame
};

}  // namespace hrc::collaboration
