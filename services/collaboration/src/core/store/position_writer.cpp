#include "core/store/position_writer.hpp"

#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

namespace hrc::collaboration::store {

struct PositionWriter::State {
  explicit State(TaskStore s, std::chrono::milliseconds r) : store(std::move(s)), retry(r) {}
  TaskStore store;  // used by the writing thread only
  const std::chrono::milliseconds retry;

  mutable std::mutex m;
  std::condition_variable cv;
  struct Position {
    std::string task;
    std::vector<RobotPosition> robots;
  };
  std::optional<Position> pending;
  std::uint64_t posted{0};   // sequence number of the last post
  std::uint64_t settled{0};  // every post up to this one is written or dropped
  bool stop{false};
  bool done{false};
  bool in_flight{false};     // a write is under way (its position already taken from pending)
  bool failing{false};
  std::string error;

  void run() {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      cv.wait(lock, [&] { return pending || stop; });
      if (!pending) break;
      Position p = std::move(*pending);
      pending.reset();
      const std::uint64_t seq = posted;
      in_flight = true;
      lock.unlock();
      const Status written = store.save_position(p.task, p.robots);  // may block: nothing waits on it
      lock.lock();
      in_flight = false;
      if (written) {
        failing = false;
        settled = std::max(settled, seq);
      } else {
        failing = true;
        error = written.error().message;
        if (!pending) pending = std::move(p);  // keep it, unless a newer one came meanwhile
        if (stop) break;
        cv.wait_for(lock, retry, [&] { return stop; });
      }
      cv.notify_all();
      if (stop && !pending) break;
    }
    done = true;
    cv.notify_all();
  }
};

PositionWriter::PositionWriter(std::shared_ptr<State> state) : state_(std::move(state)) {}

Result<std::unique_ptr<PositionWriter>> PositionWriter::open(const std::string& location, const std::string& scope,
                                                             std::chrono::milliseconds retry) {
  auto store = TaskStore::open(location, scope);
  if (!store) return store.error();
  auto state = std::make_shared<State>(std::move(*store), retry);
  std::thread([state] { state->run(); }).detach();  // owns a reference: may outlive the writer
  return std::unique_ptr<PositionWriter>(new PositionWriter(std::move(state)));
}

PositionWriter::~PositionWriter() {
  std::unique_lock<std::mutex> lock(state_->m);
  state_->stop = true;
  state_->cv.notify_all();
  state_->cv.wait_for(lock, std::chrono::seconds(2), [&] { return state_->done; });
}

void PositionWriter::post(std::string task, std::vector<RobotPosition> robots) {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->pending = State::Position{std::move(task), std::move(robots)};
  ++state_->posted;
  state_->cv.notify_all();
}

void PositionWriter::discard() {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->pending.reset();
  state_->settled = state_->posted;
  state_->cv.notify_all();
}

bool PositionWriter::flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(state_->m);
  const std::uint64_t target = state_->posted;
  return state_->cv.wait_for(lock, timeout, [&] { return state_->settled >= target && !state_->in_flight; });
}

bool PositionWriter::failing() const {
  std::lock_guard<std::mutex> lock(state_->m);
  return state_->failing;
}

std::string PositionWriter::last_error() const {
  std::lock_guard<std::mutex> lock(state_->m);
  return state_->error;
}

}  // namespace hrc::collaboration::store
