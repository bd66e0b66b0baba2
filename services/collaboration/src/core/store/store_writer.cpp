#include "core/store/store_writer.hpp"

#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace hrc::collaboration::store {

struct PendingWrites {
  struct Position {
    std::string task;
    std::vector<RobotPosition> robots;
  };
  std::map<std::string, AuthoredTask> tasks;
  std::map<std::string, std::string> state;
  std::optional<Position> position;
  bool empty() const { return tasks.empty() && state.empty() && !position; }
  /// Puts back what `failed` still holds, unless a newer one of the same thing came meanwhile.
  void restore(PendingWrites&& failed) {
    for (auto& [name, t] : failed.tasks) tasks.try_emplace(name, std::move(t));
    for (auto& [key, v] : failed.state) state.try_emplace(key, std::move(v));
    if (!position) position = std::move(failed.position);
  }
};

struct StoreWriter::State {
  State(TaskStore s, std::chrono::milliseconds r) : store(std::move(s)), retry(r) {}
  TaskStore store;  // used by the writing thread only
  const std::chrono::milliseconds retry;

  mutable std::mutex m;
  std::condition_variable cv;
  PendingWrites pending;
  std::uint64_t posted{0};   // sequence number of the last post
  std::uint64_t settled{0};  // every post up to this one is written or dropped
  bool in_flight{false};     // a batch is being written (already taken from pending)
  bool stop{false};
  bool abandoned{false};  // nothing more is written
  bool done{false};
  bool failing{false};
  std::string error;

  /// Writes a batch, oldest kind first (tasks, state, then the position); what is written is
  /// removed from it, so on failure the batch holds what is left.
  Status write(PendingWrites& b) {
    for (auto it = b.tasks.begin(); it != b.tasks.end(); it = b.tasks.erase(it))
      if (auto s = store.save(it->second); !s) return s;
    for (auto it = b.state.begin(); it != b.state.end(); it = b.state.erase(it))
      if (auto s = store.set_meta(it->first, it->second); !s) return s;
    if (b.position) {
      if (auto s = store.save_position(b.position->task, b.position->robots); !s) return s;
      b.position.reset();
    }
    return {};
  }

  void run() {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      cv.wait(lock, [&] { return !pending.empty() || stop; });
      if (pending.empty()) break;
      PendingWrites batch = std::move(pending);
      pending = {};
      const std::uint64_t seq = posted;
      in_flight = true;
      lock.unlock();
      const Status written = write(batch);  // may block: nothing waits on it
      lock.lock();
      in_flight = false;
      if (written) {
        failing = false;
        settled = std::max(settled, seq);
      } else {
        failing = true;
        error = written.error().message;
        if (!abandoned) pending.restore(std::move(batch));
        if (stop) break;
        cv.wait_for(lock, retry, [&] { return stop; });
      }
      cv.notify_all();
      if (stop && pending.empty()) break;
    }
    done = true;
    cv.notify_all();
  }

  void posted_one() {
    ++posted;
    if (abandoned) {
      pending = {};
      settled = posted;
    }
    cv.notify_all();
  }
};

StoreWriter::StoreWriter(std::shared_ptr<State> state) : state_(std::move(state)) {}

Result<std::unique_ptr<StoreWriter>> StoreWriter::open(const std::string& location, const std::string& scope,
                                                       std::chrono::milliseconds retry) {
  auto store = TaskStore::open(location, scope);
  if (!store) return store.error();
  auto state = std::make_shared<State>(std::move(*store), retry);
  std::thread([state] { state->run(); }).detach();  // owns a reference: may outlive the writer
  return std::unique_ptr<StoreWriter>(new StoreWriter(std::move(state)));
}

StoreWriter::~StoreWriter() {
  std::unique_lock<std::mutex> lock(state_->m);
  state_->stop = true;
  state_->cv.notify_all();
  state_->cv.wait_for(lock, std::chrono::seconds(2), [&] { return state_->done; });
}

void StoreWriter::post_position(std::string task, std::vector<RobotPosition> robots) {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->pending.position = PendingWrites::Position{std::move(task), std::move(robots)};
  state_->posted_one();
}

void StoreWriter::post_task(AuthoredTask task) {
  std::lock_guard<std::mutex> lock(state_->m);
  std::string name = task.name;
  state_->pending.tasks.insert_or_assign(std::move(name), std::move(task));
  state_->posted_one();
}

void StoreWriter::post_state(std::string key, std::string value) {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->pending.state.insert_or_assign(std::move(key), std::move(value));
  state_->posted_one();
}

void StoreWriter::discard_position() {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->pending.position.reset();
  if (state_->pending.empty()) state_->settled = state_->posted;
  state_->cv.notify_all();
}

void StoreWriter::abandon() {
  std::lock_guard<std::mutex> lock(state_->m);
  state_->abandoned = true;
  state_->pending = {};
  state_->settled = state_->posted;
  state_->cv.notify_all();
}

bool StoreWriter::flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(state_->m);
  const std::uint64_t target = state_->posted;
  return state_->cv.wait_for(lock, timeout, [&] { return state_->settled >= target && !state_->in_flight; });
}

bool StoreWriter::failing() const {
  std::lock_guard<std::mutex> lock(state_->m);
  return state_->failing;
}

std::string StoreWriter::last_error() const {
  std::lock_guard<std::mutex> lock(state_->m);
  return state_->error;
}

}  // namespace hrc::collaboration::store
