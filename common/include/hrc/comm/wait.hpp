#pragma once
/// @file wait.hpp
/// Waiting on a condition with a deadline (never a fixed sleep).
#include <chrono>
#include <thread>

namespace hrc::comm {

/// Polls `pred` every `step` until it holds or `timeout` passes; returns its last value.
template <class Pred>
bool wait_until(Pred&& pred, std::chrono::nanoseconds timeout,
                std::chrono::nanoseconds step = std::chrono::milliseconds(5)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(step);
  }
}

}  // namespace hrc::comm
