#pragma once
// Asserts the liveliness of MANUAL_BY_TOPIC writers at a third of their lease, from one thread per
// participant: what AUTOMATIC liveliness would do, but through DataWriter::assert_liveliness(), which
// also sends a HEARTBEAT (see fastdds_qos.cpp for why hrc's reliable writers need that).
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

namespace hrc::comm::detail::fastdds {

class LivelinessTicker {
 public:
  using Clock = std::chrono::steady_clock;

  LivelinessTicker() = default;
  LivelinessTicker(const LivelinessTicker&) = delete;
  LivelinessTicker& operator=(const LivelinessTicker&) = delete;
  ~LivelinessTicker() { stop(); }

  /// Stops the thread; no assert_fn runs after stop() returns.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  /// Calls `assert_fn` every `lease / 3` until remove(key). The thread starts with the first writer.
  void add(const void* key, std::chrono::nanoseconds lease, std::function<void()> assert_fn) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto period = std::chrono::duration_cast<Clock::duration>(lease / 3);
    entries_[key] = Entry{period, Clock::now() + period, std::move(assert_fn)};
    if (!thread_.joinable() && !stop_) thread_ = std::thread([this] { run(); });
    cv_.notify_all();
  }

  /// After remove() returns, the writer's assert_fn is not running and will not be called again.
  void remove(const void* key) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return running_ != key; });
    entries_.erase(key);
  }

 private:
  struct Entry {
    Clock::duration period;
    Clock::time_point next;
    std::function<void()> assert_fn;
  };

  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      auto wake = Clock::now() + std::chrono::seconds(1);
      for (auto& [key, e] : entries_) wake = std::min(wake, e.next);
      cv_.wait_until(lock, wake, [&] { return stop_; });
      const auto now = Clock::now();
      for (auto& [key, e] : entries_) {
        if (stop_ || e.next > now) continue;
        e.next = now + e.period;
        running_ = key;
        auto fn = e.assert_fn;
        lock.unlock();
        fn();
        lock.lock();
        running_ = nullptr;
        cv_.notify_all();
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<const void*, Entry> entries_;
  const void* running_{nullptr};
  bool stop_{false};
  std::thread thread_;
};

}  // namespace hrc::comm::detail::fastdds
