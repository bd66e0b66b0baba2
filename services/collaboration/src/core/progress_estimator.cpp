#include "core/progress_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Status validate(const ProgressConfig& cfg) {
  if (cfg.sqrt_exponent < 0.0 || cfg.sqrt_exponent > 1.0)
    return make_error(ErrorCode::InvalidArgument, "progress.sqrt_exponent must be in [0, 1]");
  if (cfg.smoothing < 0.0 || cfg.smoothing > 2.0)
    return make_error(ErrorCode::InvalidArgument, "progress.smoothing must be in [0, 2]");
  return {};
}

ProgressEstimator::ProgressEstimator(PcaProjection projection, std::vector<Vec2> curve,
                                     ProgressConfig cfg)
    : proj_(std::move(projection)), curve_(std::move(curve)), cfg_(cfg) {
  norm_.resize(curve_.size() + 1, 1.0);
  for (std::size_t i = 1; i <= curve_.size(); ++i)
    norm_[i] = 1.0 / std::pow(static_cast<double>(i), cfg_.sqrt_exponent);
  reset();
}

void ProgressEstimator::reset(double tempo, double start) {
  if (!(tempo > 0.0) || !std::isfinite(tempo)) tempo = 1.0;
  start = std::isfinite(start) ? std::clamp(start, 0.0, 1.0) : 0.0;
  const std::size_t n = curve_.size();
  start_ = std::min(n, static_cast<std::size_t>(std::lround(start * static_cast<double>(n))));
  prev_.assign(n + 1, kInf);
  cur_.assign(n + 1, kInf);
  prev_[start_] = 0.0;  // D[0][0] = 0: the first live frame aligns with the group start (or the resumed sample)
  progress_ = n == 0 ? 0.0 : static_cast<double>(start_) / static_cast<double>(n);
  track_p_ = progress_;
  track_v_ = curve_.empty() ? 0.0 : tempo / static_cast<double>(curve_.size());
}

double ProgressEstimator::push(const Vec9& v) {
  const std::size_t n = curve_.size();
  if (n == 0) return progress_ = 1.0;
  const Vec2 f = proj_.project(v);
  cur_[0] = kInf;
  double best = kInf;
  std::size_t arg = 1;
  for (std::size_t i = std::max<std::size_t>(1, start_); i <= n; ++i) {
    cur_[i] = (curve_[i - 1] - f).norm() + std::min({prev_[i], prev_[i - 1], cur_[i - 1]});
    const double score = cur_[i] * norm_[std::max<std::size_t>(1, i - start_)];
    if (score < best) { best = score; arg = i; }
  }
  std::swap(prev_, cur_);
  double p = static_cast<double>(arg) / static_cast<double>(n);
  if (cfg_.smoothing > 0.0) {
    // alpha-beta filter, one step per frame; beta = alpha^2 / (2 - alpha) (critically damped pair).
    const double alpha = 1.0 - std::exp(-1.0 / (cfg_.smoothing * static_cast<double>(n)));
    const double beta = alpha * alpha / (2.0 - alpha);
    const double pred = track_p_ + track_v_;
    const double innov = p - pred;
    track_p_ = std::clamp(pred + alpha * innov, 0.0, 1.0);
    track_v_ = std::max(0.0, track_v_ + beta * innov);
    p = track_p_;
  }
  progress_ = cfg_.monotonic ? std::max(progress_, p) : p;
  return progress_;
}

}  // namespace hrc::collaboration
