#pragma once
/// @file subscriber.hpp
/// Typed subscriber over the untyped detail::Reader.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <utility>

#include "hrc/comm/detail/seam.hpp"
#include "hrc/comm/wait.hpp"

namespace hrc::comm {

template <DdsType T>
class Subscriber {
 public:
  using Callback = std::function<void(const T&, const SampleInfo&)>;
  struct State {
    std::atomic<std::uint64_t> callback_errors{0};
  };

  Subscriber(std::unique_ptr<detail::Reader> r, std::shared_ptr<State> s)
      : reader_(std::move(r)), state_(std::move(s)) {}
  Subscriber(Subscriber&&) noexcept = default;
  Subscriber& operator=(Subscriber&&) noexcept = default;

  /// Next sample, for subscribers created without a callback.
  std::optional<std::pair<T, SampleInfo>> take() {
    std::pair<T, SampleInfo> out;
    if (!reader_->take(&out.first, out.second)) return std::nullopt;
    return out;
  }
  std::int32_t matched_count() const { return reader_->matched_count(); }
  bool wait_for_matched(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return wait_until([&] { return matched_count() >= n; }, timeout);
  }
  /// Exceptions thrown by the callback (each one dropped its sample).
  std::uint64_t callback_errors() const { return state_->callback_errors.load(); }

 private:
  std::unique_ptr<detail::Reader> reader_;
  std::shared_ptr<State> state_;
};

}  // namespace hrc::comm
