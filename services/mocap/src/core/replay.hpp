#pragma once
/// @file replay.hpp
/// Replays a recorded motion clip in real time: which frames are due after `elapsed` seconds of replay,
/// optionally looping. Pure: the caller supplies the clock.
#include <cstdint>
#include <vector>

#include "core/motion_clip.hpp"

namespace hrc::mocap {

/// A frame to publish: its sequence number over the whole replay and its time on the replay clock.
struct DueFrame {
  std::uint64_t seq;
  double replay_time_s;
  collaboration::Vec9 pose;
};

class Replay {
 public:
  /// `clip` must have at least two frames with increasing timestamps (see collaboration::resample).
  Replay(collaboration::MotionClip clip, bool loop);
  /// Frames due in (last call, elapsed_s], in order. After the end of a non-looping clip: none.
  std::vector<DueFrame> due(double elapsed_s);
  bool finished() const { return finished_; }
  double duration_s() const { return duration_; }

 private:
  collaboration::MotionClip clip_;
  bool loop_;
  double duration_;   ///< one pass, including one frame period so that loops are evenly spaced
  std::uint64_t next_seq_{0};
  bool finished_{false};
};

}  // namespace hrc::mocap
