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
  if (cfg.max_speedup < 0 || cfg.max_speedup > 10)
    return make_error(ErrorCode::InvalidArgument, "trigger.max_speedup must be 0 (off) or in [1, 10]");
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
    : TriggerDetector(std::move(projection), std::vector<std::vector<Vec2>>{std::move(curve)}, cfg, rate_hz) {}

TriggerDetector::TriggerDetector(PcaProjection projection, std::vector<std::vector<Vec2>> curves,
                                 TriggerConfig cfg, double rate_hz)
    : proj_(std::move(projection)), cfg_(cfg), rate_hz_(rate_hz) {
  if (curves.empty()) curves.emplace_back();
  for (auto& c : curves) {
    const std::size_t n = c.size();
    const double eps = trigger_threshold(cfg, n, proj_.spread);
    const double tail = cfg.tail_factor * eps / static_cast<double>(std::max<std::size_t>(n, 1));
    templates_.push_back({Spring(std::move(c), cfg.tail_fraction, cfg.max_speedup - 1), eps, static_cast<double>(n) / rate_hz, tail});
  }
}

void TriggerDetector::reset() {
  for (auto& tp : templates_) tp.spring.reset();
  times_.clear();
  cand_.reset();
  last_d_ = last_score_ = 0.0;
}

std::optional<Detection> TriggerDetector::push(double t, const Vec9& v) {
  times_.push_back(t);
  const Vec2 x = proj_.project(v);
  for (auto& tp : templates_) tp.spring.push(x);
  auto det = decide(t);
  if (det) reset();
  return det;
}

std::optional<Detection> TriggerDetector::decide(double t) {
  // Best admissible template: below its eps, end gate passed, plausible match duration.
  double best = kInf;
  std::size_t best_k = 0;
  last_score_ = kInf;
  for (std::size_t k = 0; k < templates_.size(); ++k) {
    const auto& tp = templates_[k];
    const double d = tp.spring.distance();
    const double score = d / tp.eps;
    if (score < last_score_) { last_score_ = score; last_d_ = d; }
    if (!(score < 1.0) || score >= best) continue;
    if (cfg_.tail_fraction > 0.0 && tp.spring.tail_mean_cost() > tp.tail_limit) continue;
    const double len = t - times_[static_cast<std::size_t>(tp.spring.match_start())] + 1.0 / rate_hz_;
    if (len < cfg_.min_duration_ratio * tp.duration || len > cfg_.max_duration_ratio * tp.duration) continue;
    best = score;
    best_k = k;
  }
  if (best < 1.0 && (!cand_ || best < cand_score_)) {
    const auto& sp = templates_[best_k].spring;
    cand_ = Detection{t, t, times_[static_cast<std::size_t>(sp.match_start())], sp.distance()};
    cand_score_ = best;
    cand_template_ = best_k;
    cand_end_ = sp.now();
  }
  if (!cand_) return std::nullopt;
  bool confirmed = (t - cand_->match_end) >= cfg_.confirm_s - 1e-9;
  if (cfg_.confirm == ConfirmMode::Spring) {
    confirmed = true;  // no live path of any template can still beat the candidate's score
    for (const auto& tp : templates_)
      if (tp.spring.can_improve(cand_score_ * tp.eps, cand_end_)) confirmed = false;
  }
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
