#pragma once
/// @file task_store.hpp
/// Store of authored tasks by name, plus the acting progress (current group per robot) so a
/// service can resume after a restart. SQLite (a file) by default, PostgreSQL for a URI.

#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "core/authored_task.hpp"

namespace hrc::collaboration {

namespace store {
class SqlConnection;
}

/// Where one robot is in its task: the group (index into full_sequence()) and, inside a
/// Synchronize / Empty group, the progress there.
struct RobotPosition {
  std::string robot;
  std::size_t group{0};
  double progress{0.0};
};

/// A robot's position as one scope (acting service) recorded it.
struct ScopedPosition {
  std::string scope;
  RobotPosition position;
};

/// Where the service and `hrc-collab tasks` keep tasks when nothing is configured (XDG base
/// directories, never the working directory): `$XDG_STATE_HOME/hrc/collaboration.db`, else
/// `~/.local/state/hrc/collaboration.db`, else `<tmp>/hrc/collaboration.db`.
std::string default_task_store_location();

/// A small SQL store. Tables (created when missing): `tasks(name, json, updated)`, shared by
/// everyone using the database; and, per scope (one acting service, e.g. "hrc/collaboration"),
/// `acting_group(scope, task, robot, group_index)`, `acting_progress(scope, task, robot,
/// group_index, fraction)` and `service_state(scope, key, value)`. So several services (stations,
/// cells) can share one database, even act the same task, without taking each other's place.
/// Not thread-safe; use one per thread.
class TaskStore {
 public:
  /// Opens the store at `location`: a PostgreSQL URI (`postgresql://[user[:password]@][host][:port]/db`
  /// or `postgresql:///db?host=/socket/dir`, the database must exist) or else an SQLite file,
  /// created when missing (":memory:" works too). Acting positions and state are read and written
  /// in `scope`. A store of the first layout (tables progress, group_progress, meta without a
  /// scope) is migrated into `scope` on first open.
  static Result<TaskStore> open(const std::string& location, const std::string& scope = "");
  TaskStore(TaskStore&&) noexcept;
  TaskStore& operator=(TaskStore&&) noexcept;
  ~TaskStore();

  /// Where the store is, as it may be logged (a URI's password is replaced by ***).
  const std::string& location() const;
  /// The scope of the acting positions and state.
  const std::string& scope() const { return scope_; }

  /// Inserts or replaces the task (its JSON) and its robots' progress, in one transaction.
  Status save(const AuthoredTask& task);
  /// Loads a task by name; its current_group is this scope's (acting_group, 0 where none), and
  /// current_progress is acting_progress where it was recorded in that same group (else 0).
  Result<AuthoredTask> load(const std::string& name) const;
  /// Every scope's recorded position of the task's robots (sorted by scope, robot), to see who
  /// acts a shared task where. The progress is 0 where it was recorded in another group.
  Result<std::vector<ScopedPosition>> positions(const std::string& task) const;
  /// All state entries (key, value) of this scope, sorted by key (to copy a store).
  Result<std::vector<std::pair<std::string, std::string>>> meta_entries() const;
  /// Names of all stored tasks, sorted.
  Result<std::vector<std::string>> list() const;
  /// Deletes the task and its acting positions in every scope.
  Status remove(const std::string& name);
  /// Records the current group of one robot (called on each GroupActivated event).
  Status save_progress(const std::string& task, const std::string& robot, std::size_t group);
  /// Current group of a robot, NotFound if none recorded.
  Result<std::size_t> load_progress(const std::string& task, const std::string& robot) const;
  /// Records how far a robot's Synchronize / Empty group has come, fraction in [0, 1] (throttled
  /// by the service), so that a restart resumes inside the group instead of at its start.
  Status save_group_progress(const std::string& task, const std::string& robot, std::size_t group, double fraction);
  /// Records the position of several robots of one task at once (one transaction): each robot's
  /// group (as save_progress) and its progress there (as save_group_progress).
  Status save_position(const std::string& task, const std::vector<RobotPosition>& robots);
  /// Stores a small named value of this scope (e.g. which task the service was acting), replacing
  /// the previous one.
  Status set_meta(const std::string& key, const std::string& value);
  /// Value stored under key, NotFound if none.
  Result<std::string> meta(const std::string& key) const;

 private:
  TaskStore(std::unique_ptr<store::SqlConnection> db, std::string scope);
  Status put_progress(const std::string& task, const std::string& robot, std::size_t group);
  Status put_group_progress(const std::string& task, const std::string& robot, std::size_t group, double fraction);
  /// Both rows of each robot, inside the caller's transaction.
  Status put_positions(const std::string& task, const std::vector<RobotPosition>& robots);
  /// The recorded positions of a task (two queries, whatever the number of robots), in this scope
  /// or in all; progress counts only where it was recorded in the same group.
  Result<std::vector<ScopedPosition>> read_positions(const std::string& task, bool this_scope) const;
  std::unique_ptr<store::SqlConnection> db_;
  std::string scope_;
};

}  // namespace hrc::collaboration
