#pragma once
/// @file position_writer.hpp
/// Stores the acting position of a task from a thread of its own, so that a slow, frozen or
/// unreachable database never holds up the frames, the triggers and the robot commands. Only the
/// latest position matters: a new one replaces the one still waiting. A failed write is retried
/// until the store takes it.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "core/task_store.hpp"

namespace hrc::collaboration::store {

class PositionWriter {
 public:
  /// Opens a connection of its own to `location`, positions in `scope` (a TaskStore is used by
  /// one thread only) and starts the writing thread; a failed write is tried again every `retry`.
  static Result<std::unique_ptr<PositionWriter>> open(const std::string& location, const std::string& scope = "",
                                                      std::chrono::milliseconds retry = std::chrono::milliseconds(500));
  /// Writes what is still waiting if the store answers within 2 s, then stops (the thread is left
  /// to finish on its own when the database does not answer).
  ~PositionWriter();
  PositionWriter(const PositionWriter&) = delete;
  PositionWriter& operator=(const PositionWriter&) = delete;

  /// Replaces the position waiting to be written. Never waits for the database.
  void post(std::string task, std::vector<RobotPosition> robots);
  /// Drops a position still waiting (a new run starts; its first position is written directly).
  void discard();
  /// Waits until every position posted so far is written (or dropped) and no write is under way;
  /// false on timeout.
  bool flush(std::chrono::milliseconds timeout);
  /// True from a failed write until a write succeeds; the error of the last failure.
  bool failing() const;
  std::string last_error() const;

 private:
  struct State;
  explicit PositionWriter(std::shared_ptr<State> state);
  std::shared_ptr<State> state_;
};

}  // namespace hrc::collaboration::store
