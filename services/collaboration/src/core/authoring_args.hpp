#pragma once
/// @file authoring_args.hpp
/// The arguments of an authoring command (key = value strings, as the service's AuthoringCommand
/// carries them) parsed into the inputs of the AuthoringSession's operations. Every error names
/// the argument and what it allows, so the node only maps a command to these calls.

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/authored_task.hpp"
#include "core/result.hpp"

namespace hrc::collaboration {

using AuthoringArgs = std::map<std::string, std::string>;

/// Longest robot action an "assign" may give a Trigger group, seconds.
inline constexpr double kMaxActionDurationS = 3600.0;

/// `key` as a finite number.
Result<double> arg_number(const AuthoringArgs& args, const std::string& key);
/// `key` as a non-negative integer (at most 1e9).
Result<std::size_t> arg_index(const AuthoringArgs& args, const std::string& key);

/// "robots": comma-separated robot names; `defaults` when absent. Must name at least one.
Result<std::vector<std::string>> parse_robots(const AuthoringArgs& args, std::vector<std::string> defaults);

/// "robot": the index of that robot's sequence in `task`; the first robot when absent.
Result<std::size_t> parse_robot_index(const AuthoredTask& task, const AuthoringArgs& args);

/// A stretch of `clip` as frame indices [first, second): "begin" / "end" (indices, end exclusive),
/// or "start_s" / "end_s" (seconds on the clip's clock, i.e. the recorded frames' timestamps; end
/// inclusive), which must lie inside the clip.
Result<std::pair<std::size_t, std::size_t>> parse_frame_range(const MotionClip& clip, const AuthoringArgs& args);

/// A new group over a stretch of `clip`: "type" trigger (default) or synchronize, "name" (default
/// group_<first frame>) and the frame range of parse_frame_range.
Result<Group> parse_group(const MotionClip& clip, const AuthoringArgs& args);

/// The duration of the robot action assigned to `group`: "duration_s" in (0, kMaxActionDurationS];
/// when absent, the group's own duration for a Synchronize group (its trajectory must last as long)
/// and 1 s for a Trigger group.
Result<double> parse_action_duration(const Group& group, double clip_rate_hz, const AuthoringArgs& args);

/// teach_missed's "within": how long before the command the missed performance may have ended,
/// seconds in (0, kTeachMaxSearchSeconds]; kTeachSearchSeconds when absent.
Result<double> parse_teach_window(const AuthoringArgs& args);

/// "waypoints" "q0,q1,..;q0,q1,.." (at least 2 joint vectors of one dimension, finite numbers),
/// evenly spaced over `duration_s`; "command" the action's optional name.
Result<RobotClip> parse_robot_clip(const AuthoringArgs& args, double duration_s);

}  // namespace hrc::collaboration
