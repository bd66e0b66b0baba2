#include "core/trigger_detector.hpp"

#include <cmath>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Status validate(const TriggerConfig& cfg) {
  if (!(cfg.a > 0.0) || cfg.a > 100.0) return make_error(ErrorCode::InvalidArgument, "trigger.a must be in (0, 100]");
  if (cfg.confirm_s < 0.0 || cfg.confirm_s > 2.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.confirm_s must be in [0, 2]");
  if (cfg.min_duration_ratio < 0.0 || cfg.min_duration_ratio > 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.min_duration_ratio must be in [0, 1]");
  if (cfg.tail_fraction < 0.0 || cfg.tail_fraction > 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.tail_fraction must be in [0, 1]");
  if (!(cfg.tail_factor > 0.0) || cfg.tail_factor > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.tail_factor must be in (0, 10]");
  if (cfg.max_duration_ratio < 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.max_duration_ratio must be >= 1");
  return {};
}

double trigger_threshold(const TriggerConfig& cfg, std::size_t n, double spread) {
  const double base = cfg.a * static_cast<double>(n);
  return cfg.threshold == ThresholdMode::Absolute ? base : base * std::max(spread, 1e-3);
}

TriggerDetector::TriggerDetector(PcaProjection projection, std::vector<Vec2> curve,
                                 TriggerConfig cfg, double rate_hz)
    : proj_(std::move(projection)),
      spring_(curve, cfg.tail_fraction),
      cfg_(cfg),
      rate_hz_(rate_hz),
      eps_(trigger_threshold(cfg, curve.size(), proj_.spread)),
      templ_duration_(static_cast<double>(curve.size()) / rate_hz),
      tail_limit_(cfg.tail_factor * eps_ / static_cast<double>(std::max<std::size_t>(curve.size(), 1))) {}

void TriggerDetector::reset() {
  spring_.reset();
  times_.clear();
  cand_.reset();
  last_d_ = 0.0;
}

std::optional<Detection> TriggerDetector::push(double t, const Vec9& v) {
  times_.push_back(t);
  const double d = spring_.push(proj_.project(v));
  last_d_ = d;
  auto det = decide(t, d);
  if (det) reset();
  return det;
}

std::optional<Detection> TriggerDetector::decide(double t, double d) {
  const bool tail_ok = cfg_.tail_fraction <= 0.0 || spring_.tail_mean_cost() <= tail_limit_;
  if (d < eps_ && tail_ok && (!cand_ || d < cand_->distance)) {
    const auto s = static_cast<std::size_t>(spring_.match_start());
    const double start = times_[s];
    const double len = t - start + 1.0 / rate_hz_;
    if (len >= cfg_.min_duration_ratio * templ_duration_ &&
        len <= cfg_.max_duration_ratio * templ_duration_) {
      cand_ = Detection{t, t, start, d};
      cand_end_ = spring_.now();
    }
  }
  if (!cand_) return std::nullopt;
  const bool confirmed = cfg_.confirm == ConfirmMode::LocalMin
                             ? (t - cand_->match_end) >= cfg_.confirm_s - 1e-9
                             : !spring_.can_improve(cand_->distance, cand_end_);
  if (!confirmed) return std::nullopt;
  Detection out = *cand_;
  out.time = t;
  return out;
}

NaiveTriggerDetector::NaiveTriggerDetector(PcaProjection projection, std::vector<Vec2> curve,
                                           TriggerConfig cfg, double /*rate_hz*/)
    : proj_(std::move(projection)),
      curve_(std::move(curve)),
      cfg_(cfg),
      eps_(trigger_threshold(cfg, curve_.size(), proj_.spread)),
      window_(curve_.size()),
      ordered_(curve_.size()) {}

void NaiveTriggerDetector::reset() {
  count_ = 0;
  cand_.reset();
  last_d_ = 0.0;
}

std::optional<Detection> NaiveTriggerDetector::push(double t, const Vec9& v) {
  const std::size_t n = curve_.size();
  window_[count_ % n] = proj_.project(v);
  ++count_;
  if (count_ < n) return std::nullopt;
  for (std::size_t k = 0; k < n; ++k) ordered_[k] = window_[(count_ + k) % n];
  const double d = dtw_distance(ordered_.data(), n, curve_.data(), n, row_a_, row_b_);
  last_d_ = d;
  if (d < eps_ && (!cand_ || d < cand_->distance)) cand_ = Detection{t, t, t, d};
  if (cand_ && (t - cand_->match_end) >= cfg_.confirm_s - 1e-9) {
    Detection out = *cand_;
    out.time = t;
    reset();
    return out;
  }
  return std::nullopt;
}

}  // namespace hrc::collaboration
