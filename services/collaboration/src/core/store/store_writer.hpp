#pragma once
/// @file store_writer.hpp
/// Writes to a task store from a thread of its own, so that a slow, frozen or unreachable
/// database never holds up the frames, the triggers and the robot commands of an acting task.
/// Only the latest of each thing matters: a newer position, task snapshot (by name) or state
/// value (by key) replaces one still waiting. A failed write is retried until the store takes it.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "core/task_store.hpp"

namespace hrc::collaboration::store {

class StoreWriter {
 public:
  /// Opens a connection of its own to `location`, in `scope` (a TaskStore is used by one thread
  /// only), and starts the writing thread; a failed write is tried again every `retry`.
  static Result<std::unique_ptr<StoreWriter>> open(const std::string& location, const std::string& scope = "",
                                                   std::chrono::milliseconds retry = std::chrono::milliseconds(500));
  /// Writes what is still waiting if the store answers within 2 s, then stops (the thread is left
  /// to finish on its own when the database does not answer).
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  /// Replaces the acting position waiting to be written (TaskStore::save_position).
  void post_position(std::string task, std::vector<RobotPosition> robots);
  /// Replaces the snapshot of this task waiting to be written (TaskStore::save). Written before
  /// a position waiting at the same time, which is newer.
  void post_task(AuthoredTask task);
  /// Replaces the state value of `key` waiting to be written (TaskStore::set_meta).
  void post_state(std::string key, std::string value);
  /// Drops a position still waiting (a new run starts; its first position is written directly).
  void discard_position();
  /// Drops everything waiting and writes nothing posted from now on (another service took this
  /// scope: what this one would write is no longer its own). A write already under way finishes.
  void abandon();
  /// Waits until everything posted so far is written (or dropped) and no write is under way;
  /// false on timeout. Never waits on its own: none of the post calls block on the database.
  bool flush(std::chrono::milliseconds timeout);
  /// True from a failed write until a write succeeds; the error of the last failure.
  bool failing() const;
  std::string last_error() const;

 private:
  struct State;
  explicit StoreWriter(std::shared_ptr<State> state);
  std::shared_ptr<State> state_;
};

}  // namespace hrc::collaboration::store
