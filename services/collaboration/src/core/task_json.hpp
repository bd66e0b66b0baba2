#pragma once
/// @file task_json.hpp
/// Pure JSON serialisation of an authored task (clip, groups, robot sequences, current group).

#include <string>

#include "core/authored_task.hpp"

namespace hrc::collaboration {

/// Serialises the task to a JSON string (schema "hrc.collaboration.task/1").
std::string task_to_json(const AuthoredTask& task);
/// Parses a task; every error names the offending field.
Result<AuthoredTask> task_from_json(const std::string& text);

}  // namespace hrc::collaboration
