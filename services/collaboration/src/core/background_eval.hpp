#pragma once
/// @file background_eval.hpp
/// How often a task's Trigger groups fire on motion that holds none of their gestures: a user's
/// ordinary work recorded in the cell (`hrc collab eval-background`). Beyond the paper, whose
/// false detections are only those between the labelled gestures of its protocol: a cell's
/// integrator needs the spurious starts per minute of the robot, gesture by gesture, in the cell's
/// own motion, before the task goes live.

#include <limits>
#include <string>
#include <vector>

#include "core/authored_task.hpp"
#include "core/collaboration_model.hpp"

namespace hrc::collaboration {

/// One Trigger group awaited over the whole background stream, re-armed after each firing.
struct BackgroundGroup {
  std::size_t group{0};                ///< full-sequence index
  std::string name;
  std::vector<double> firings;         ///< firing times (stream time)
  std::vector<double> firing_scores;   ///< the lowest score of the dip that fired (below 1)
  double lowest_score{std::numeric_limits<double>::infinity()};  ///< over the stream (TriggerScore)
  double lowest_at{0.0};               ///< its stream time
  std::size_t near_misses{0};          ///< dips of the score below 1.2 that ended without a firing
  double per_minute(double minutes) const { return minutes > 0 ? firings.size() / minutes : 0.0; }
};

struct BackgroundEval {
  std::string robot;
  double minutes{0.0};      ///< stream span
  std::size_t frames{0}, untracked{0};
  std::vector<BackgroundGroup> groups;  ///< every Trigger group of the robot, in sequence order
  std::size_t firings() const;
};

/// Runs each Trigger group of `robot` in `task` over `stream` (its own model, the group awaited from
/// the first frame and again after each firing) with `cfg`. Errors: unknown robot, no Trigger
/// group, an empty stream or one whose times do not increase (naming the frame).
Result<BackgroundEval> evaluate_background(const AuthoredTask& task, const std::string& robot,
                                           const MotionClip& stream, const ModelConfig& cfg);

}  // namespace hrc::collaboration
