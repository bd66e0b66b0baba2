#pragma once
/// @file take_authoring.hpp
/// Authoring a task from a labelled take (a recording and its groups' times), without the
/// service: what the evaluation does for every pair, and what `hrc collab tasks author` stores.

#include <string>
#include <vector>

#include "core/authored_task.hpp"
#include "core/take_io.hpp"

namespace hrc::collaboration {

/// A recorded clip made uniform: untracked frames bridged (GapPolicy::Bridge), then resampled to
/// `rate` Hz, as a live recording is at stop_recording.
Result<MotionClip> resample_recorded(MotionClip clip, double rate);

/// The task `name` authored from `take`: its clip at the take's own rate (rounded to whole Hz) and,
/// for each robot in `robots` (at least one, no name twice), the take's labelled groups. Robot
/// actions are left to assign. Errors name the take, the robot or the group.
Result<AuthoredTask> task_from_take(const Take& take, const std::string& name, const std::vector<std::string>& robots);

/// The other way, for one robot: the task's clip as a take named after the task, and the robot's
/// Trigger and Synchronize groups as its labels, from the time of a group's first frame to that of
/// its last (Empty fillers are not labelled). task_from_take of the result gives the same groups.
/// A Trigger group's examples and the robot actions are not part of a take. Errors name the robot.
Result<Take> take_from_task(const AuthoredTask& task, const std::string& robot);

}  // namespace hrc::collaboration
