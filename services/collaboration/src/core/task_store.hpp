#pragma once
/// @file task_store.hpp
/// SQLite store of authored tasks by name, plus the acting progress (current group per robot)
/// so a service can resume after a restart.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/authored_task.hpp"

namespace hrc::collaboration {

/// A small SQLite-backed store. One file, tables `tasks(name, json, updated)`,
/// `progress(task, robot, group_index)`, `group_progress(task, robot, group_index, fraction)` and
/// `meta(key, value)`. Not thread-safe; use one per thread.
class TaskStore {
 public:
  /// Opens (creates) the database file; ":memory:" works too.
  static Result<TaskStore> open(const std::filesystem::path& file);
  TaskStore(TaskStore&&) noexcept;
  TaskStore& operator=(TaskStore&&) noexcept;
  ~TaskStore();

  /// Inserts or replaces the task (its JSON, including current_group).
  Status save(const AuthoredTask& task);
  /// Loads a task by name; its current_group is taken from the progress table when present, and
  /// current_progress from group_progress where it was recorded in that same group (else 0).
  Result<AuthoredTask> load(const std::string& name) const;
  /// Names of all stored tasks, sorted.
  Result<std::vector<std::string>> list() const;
  Status remove(const std::string& name);
  /// Records the current group of one robot (called on each GroupActivated event).
  Status save_progress(const std::string& task, const std::string& robot, std::size_t group);
  /// Current group of a robot, NotFound if none recorded.
  Result<std::size_t> load_progress(const std::string& task, const std::string& robot) const;
  /// Records how far a robot's Synchronize / Empty group has come, fraction in [0, 1] (throttled
  /// by the service), so that a restart resumes inside the group instead of at its start.
  Status save_group_progress(const std::string& task, const std::string& robot, std::size_t group, double fraction);
  /// Stores a small named value (e.g. which task a service was acting), replacing the previous one.
  Status set_meta(const std::string& key, const std::string& value);
  /// Value stored under key, NotFound if none.
  Result<std::string> meta(const std::string& key) const;

 private:
  struct Impl;
  explicit TaskStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrc::collaboration
