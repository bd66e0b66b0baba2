#pragma once
/// @file publisher.hpp
/// Typed publisher over the untyped detail::Writer.
#include <chrono>
#include <memory>

#include "hrc/comm/detail/seam.hpp"
#include "hrc/comm/wait.hpp"

namespace hrc::comm {

template <DdsType T>
class Publisher {
 public:
  explicit Publisher(std::unique_ptr<detail::Writer> w) : writer_(std::move(w)) {}
  Publisher(Publisher&&) noexcept = default;
  Publisher& operator=(Publisher&&) noexcept = default;

  /// Sends one sample. Hot path: never throws; a bound violation is an InvalidArgument error naming the field.
  Status publish(const T& msg) {
    if (auto bad = TypeSupport<T>::validate(msg)) {
      return make_error(ErrorCode::InvalidArgument, std::string(TypeSupport<T>::idl_name) + "." + *bad);
    }
    return writer_->write(&msg);
  }
  /// Disposes the instance with the key of `msg` (a full sample is sent, see DDS-INTEROP.md §1.5).
  Status dispose(const T& msg) { return writer_->dispose(&msg); }
  std::int32_t matched_count() const { return writer_->matched_count(); }
  /// True once every matched reliable reader acknowledged everything written (nothing in flight).
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) { return writer_->wait_for_acknowledgments(timeout); }
  /// Waits until at least `n` readers are matched.
  bool wait_for_matched(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return wait_until([&] { return matched_count() >= n; }, timeout);
  }

 private:
  std::unique_ptr<detail::Writer> writer_;
};

}  // namespace hrc::comm
