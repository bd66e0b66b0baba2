#pragma once
/// @file tracking_gap.hpp
/// Tracking loss in a live stream (beyond the paper). A tracker that loses the operator (occlusion,
/// leaving the volume) sends frames it marks untracked; the model receives them with non-finite
/// coordinates. DTW must never see them: one NaN poisons every later cell of Algorithm 3's
/// progress alignment, and made-up positions (zeros, a held pose) can match or break a gesture.
///
/// A gap is the time since the last tracked frame. The model skips untracked frames, and when
/// tracking returns its resampler interpolates between the tracked frames on both sides, so the
/// detectors see a stream with the right timing (up to ModelConfig::max_bridge_s, 5 s; after a longer
/// gap the stream continues at the frame after it). While no frame is tracked nothing is stepped:
/// triggers cannot fire and progress holds (the robot holds). A gap longer than `max_gap_s` is
/// reported when it passes the limit and again when tracking returns. Restarting trigger matching
/// after a long gap was measured and dropped: a gesture the gap cut in two was then missed
/// (generated takes, 10 % of frames lost in 0.5-3 s bursts: 66-84 % detected with a restart after
/// 0.5-2 s, 91 % without; README "Beyond the paper" 17).

#include <cmath>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// What the model does with untracked frames.
enum class GapPolicy {
  Bridge,  ///< skip them; interpolate across the gap when tracking returns (default)
  Hold,    ///< replace them by the last tracked frame (what many trackers do); measurement baseline
  Raw,     ///< pass them on unchanged: the model before this handling; evaluation only
};

/// How one received frame is to be handled.
enum class GapStep {
  Track,     ///< a tracked frame, no long gap before it
  Skip,      ///< an untracked frame inside a gap (short so far, or already reported)
  Lost,      ///< an untracked frame with which the gap passes max_gap_s (reported once per gap)
  Restored,  ///< the first tracked frame after a gap longer than max_gap_s (the frame is used)
};

/// A frame is tracked if its time and all nine coordinates are finite.
inline bool is_tracked(const MotionFrame& f) { return std::isfinite(f.t) && f.v.allFinite(); }

/// Classifies the frames of a live stream by tracking gaps. Pure bookkeeping on the frames' times
/// (the tracker's clock): a gap is also seen when tracked frames resume after a silence.
class TrackingGap {
 public:
  explicit TrackingGap(double max_gap_s) : max_gap_s_(max_gap_s) {}

  GapStep push(const MotionFrame& f);
  /// Time of the last tracked frame (the first frame's time while none was tracked).
  double last_tracked() const { return last_tracked_t_; }
  /// Length of the gap that the last Restored step ended (s).
  double gap_s() const { return gap_s_; }
  bool lost() const { return lost_; }

 private:
  double max_gap_s_;
  bool started_{false};
  bool lost_{false};
  double last_tracked_t_{0.0};
  double gap_s_{0.0};
};

inline GapStep TrackingGap::push(const MotionFrame& f) {
  if (!std::isfinite(f.t)) return GapStep::Skip;
  if (!started_) {
    started_ = true;
    last_tracked_t_ = f.t;
    if (is_tracked(f)) return GapStep::Track;
  }
  const double gap = f.t - last_tracked_t_;
  if (!f.v.allFinite()) {
    if (lost_ || !(gap > max_gap_s_)) return GapStep::Skip;
    lost_ = true;
    return GapStep::Lost;
  }
  if (!(gap > 0.0)) return GapStep::Track;  // duplicate or out of order: the resampler drops it
  last_tracked_t_ = f.t;
  if (lost_ || gap > max_gap_s_) {
    lost_ = false;
    gap_s_ = gap;
    return GapStep::Restored;
  }
  return GapStep::Track;
}

}  // namespace hrc::collaboration
