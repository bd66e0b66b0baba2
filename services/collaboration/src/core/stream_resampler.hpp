#pragma once
/// @file stream_resampler.hpp
/// Online linear resampling of a live stream onto a uniform grid (so any tracker rate works).

#include <functional>
#include <optional>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// Emits frames at t0 + k / rate_hz, interpolated between the received samples.
class StreamResampler {
 public:
  explicit StreamResampler(double rate_hz) : dt_(1.0 / rate_hz) {}
  void reset() { last_.reset(); }
  /// Pushes one received frame and calls emit for each grid frame up to its time.
  template <class F>
  void push(const MotionFrame& f, F&& emit) {
    if (!last_) {
      last_ = f;
      next_t_ = f.t + dt_;
      emit(f);
      return;
    }
    if (!(f.t > last_->t)) return;  // out-of-order or duplicate sample: drop
    while (next_t_ <= f.t + 1e-9) {
      const double w = (next_t_ - last_->t) / (f.t - last_->t);
      emit(MotionFrame{next_t_, (1.0 - w) * last_->v + w * f.v});
      next_t_ += dt_;
    }
    last_ = f;
  }

 private:
  double dt_;
  double next_t_{0.0};
  std::optional<MotionFrame> last_;
};

}  // namespace hrc::collaboration
