#pragma once
/// @file authored_task.hpp
/// Everything authored for one HRC task: the shared human clip and one TaskSequence per robot.

#include <optional>
#include <string>
#include <vector>

#include "core/motion_clip.hpp"
#include "core/task_sequence.hpp"

namespace hrc::collaboration {

/// An authored task plus the acting progress (for resuming after a restart).
struct AuthoredTask {
  std::string name;
  MotionClip clip;
  std::vector<TaskSequence> robots;       ///< each robot shares the clip with its own sequence
  std::vector<std::size_t> current_group; ///< per robot: index into full_sequence(); may be empty
  /// Slope constraint authored with the task (TriggerConfig::max_speedup: 0 = off, else [1, 10]);
  /// when set it overrides the model configuration's value. JSON: "trigger": {"max_speedup": R}.
  std::optional<int> max_speedup;
  /// per robot: progress within its current Synchronize / Empty group, [0, 1]; may be empty (0).
  /// Kept by the TaskStore (group_progress), not in the task JSON.
  std::vector<double> current_progress;
};

/// Finds the robot's sequence by name.
Result<std::size_t> find_robot(const AuthoredTask& task, const std::string& robot);

}  // namespace hrc::collaboration
