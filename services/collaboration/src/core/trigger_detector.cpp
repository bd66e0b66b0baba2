#include "core/trigger_detector.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "core/dtw.hpp"

namespace hrc::collaboration {

namespace {
/// Orthogonal projector onto the row space of P (its axes may be scaled); zero if P is degenerate.
Eigen::Matrix<double, 9, 9> plane_projector(const Eigen::Matrix<double, 2, 9>& p) {
  const Eigen::Matrix2d g = p * p.transpose();
  if (!(std::abs(g.determinant()) > 1e-18)) return Eigen::Matrix<double, 9, 9>::Zero();
  return p.transpose() * g.inverse() * p;
}
}  // namespace

Status validate(const TriggerConfig& cfg) {
  if (!(cfg.a > 0.0) || cfg.a > 100.0) return make_error(ErrorCode::InvalidArgument, "trigger.a must be in (0, 100]");
  if (cfg.confirm_s < 0.0 || cfg.confirm_s > 2.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.confirm_s must be in [0, 2]");
  if (!(cfg.confirm_min_gain >= 0.0 && cfg.confirm_min_gain <= 0.5))
    return make_error(ErrorCode::InvalidArgument, "trigger.confirm_min_gain must be in [0, 0.5]");
  if (!(cfg.confirm_score_ref >= 0.0 && cfg.confirm_score_ref <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "trigger.confirm_score_ref must be 0 (off) or in (0, 1]");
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
  if (!(cfg.velocity_weight >= 0.0) || cfg.velocity_weight > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.velocity_weight must be in [0, 10] (0 = off)");
  if (cfg.velocity_lag < 1 || cfg.velocity_lag > 10)
    return make_error(ErrorCode::InvalidArgument, "trigger.velocity_lag must be in [1, 10]");
  for (double sc : cfg.time_scales)
    if (!(sc >= 0.25) || sc > 4.0)
      return make_error(ErrorCode::InvalidArgument, "trigger.time_scales: each scale must be in [0.25, 4]");
  if (!(cfg.spatial_check >= 0.0 && cfg.spatial_check <= 10.0))
    return make_error(ErrorCode::InvalidArgument, "trigger.spatial_check must be 0 (off) or in (0, 10]");
  if (!(cfg.plane_max_out >= 0.0 && cfg.plane_max_out <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "trigger.plane_max_out must be 0 (off) or in (0, 1]");
  if (cfg.adapt_max < 0 || cfg.adapt_max > 10)
    return make_error(ErrorCode::InvalidArgument, "trigger.adapt_max must be in [0, 10] (0 = off)");
  if (!(cfg.adapt_confidence > 0.0) || cfg.adapt_confidence > 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.adapt_confidence must be in (0, 1]");
  if (!(cfg.adapt_eps_factor > 0.0) || cfg.adapt_eps_factor > 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.adapt_eps_factor must be in (0, 1]");
  if (!(cfg.relative_ratio >= 0.0) || cfg.relative_ratio >= 1.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.relative_ratio must be in [0, 1) (0 = off)");
  if (!(cfg.relative_max_score > 1.0) || cfg.relative_max_score > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.relative_max_score must be in (1, 10]");
  if (!(cfg.relative_window_s >= 0.5) || cfg.relative_window_s > 60.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.relative_window_s must be in [0.5, 60]");
  if (!(cfg.relative_quantile >= 0.05) || cfg.relative_quantile > 0.95)
    return make_error(ErrorCode::InvalidArgument, "trigger.relative_quantile must be in [0.05, 0.95]");
  if (!(cfg.tail_from_templates >= 0.0) || cfg.tail_from_templates > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.tail_from_templates must be in [0, 10] (0 = off)");
  if (!(cfg.relative_confirm_s >= 0.0) || cfg.relative_confirm_s > 2.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.relative_confirm_s must be in [0, 2]");
  if (!(cfg.verify_max_score == 0.0 || (cfg.verify_max_score > 1.0 && cfg.verify_max_score <= 10.0)))
    return make_error(ErrorCode::InvalidArgument, "trigger.verify_max_score must be 0 (off) or in (1, 10]");
  if (!(cfg.verify_a > 0.0) || cfg.verify_a > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.verify_a must be in (0, 10]");
  if (!(cfg.verify_max_gain >= 1.0) || cfg.verify_max_gain > 10.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.verify_max_gain must be in [1, 10]");
  if (!(cfg.verify_confirm_s >= 0.0) || cfg.verify_confirm_s > 2.0)
    return make_error(ErrorCode::InvalidArgument, "trigger.verify_confirm_s must be in [0, 2]");
  if (!(cfg.expect_max_score == 0.0 || (cfg.expect_max_score > 1.0 && cfg.expect_max_score <= 10.0)))
    return make_error(ErrorCode::InvalidArgument, "trigger.expect_max_score must be 0 (off) or in (1, 10]");
  if (!(cfg.expect_tolerance > 0.0) || cfg.expect_tolerance > 0.5)
    return make_error(ErrorCode::InvalidArgument, "trigger.expect_tolerance must be in (0, 0.5]");
  if (cfg.expect_cycles < 1 || cfg.expect_cycles > 10)
    return make_error(ErrorCode::InvalidArgument, "trigger.expect_cycles must be in [1, 10]");
  if (!(cfg.expect_tempo_gain >= 0.0 && cfg.expect_tempo_gain <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "trigger.expect_tempo_gain must be in [0, 1]");
  if (!(cfg.rearm_overlap >= 0.0 && cfg.rearm_overlap <= 0.9))
    return make_error(ErrorCode::InvalidArgument, "trigger.rearm_overlap must be in [0, 0.9]");
  return {};
}

double trigger_threshold(const TriggerConfig& cfg, std::size_t n, double spread) {
  const double base = cfg.a * static_cast<double>(n);
  return cfg.threshold == ThresholdMode::Absolute ? base : base * std::max(spread, 1e-3);
}

TriggerDetector::TriggerDetector(PcaProjection projection, std::vector<Vec2> curve,
                                 TriggerConfig cfg, double rate_hz)
    : TriggerDetector(std::move(projection), std::vector<std::vector<Vec2>>{std::move(curve)}, cfg, rate_hz) {}

std::vector<Vec2> time_scaled(const std::vector<Vec2>& curve, double scale) {
  if (curve.size() < 2) return curve;
  const auto n = static_cast<std::size_t>(std::max(2.0, std::round(scale * static_cast<double>(curve.size()))));
  std::vector<Vec2> out(n);
  const double step = static_cast<double>(curve.size() - 1) / static_cast<double>(n - 1);
  for (std::size_t j = 0; j < n; ++j) {
    const double pos = std::min(step * static_cast<double>(j), static_cast<double>(curve.size() - 1));
    const auto i0 = static_cast<std::size_t>(std::floor(pos));
    const std::size_t i1 = std::min(i0 + 1, curve.size() - 1);
    const double w = pos - static_cast<double>(i0);
    out[j] = (1.0 - w) * curve[i0] + w * curve[i1];
  }
  return out;
}

std::vector<Vec2> curve_velocity(const std::vector<Vec2>& curve, double rate_hz, int lag) {
  const auto L = static_cast<std::size_t>(std::max(lag, 1));
  std::vector<Vec2> v(curve.size(), Vec2::Zero());
  if (curve.size() <= L) return v;
  const double k = rate_hz / static_cast<double>(L);
  for (std::size_t i = L; i < curve.size(); ++i) v[i] = (curve[i] - curve[i - L]) * k;
  for (std::size_t i = 0; i < L; ++i) v[i] = v[L];
  return v;
}

CurveScale curve_scale(const Vec2* c, std::size_t n) {
  CurveScale out;
  if (n == 0) return out;
  for (std::size_t i = 0; i < n; ++i) out.mean += c[i];
  out.mean /= static_cast<double>(n);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (c[i] - out.mean).squaredNorm();
  out.radius = std::sqrt(ss / static_cast<double>(n));
  return out;
}

std::vector<Vec2> normalised_curve(const std::vector<Vec2>& c) {
  const CurveScale sc = curve_scale(c.data(), c.size());
  std::vector<Vec2> out;
  out.reserve(c.size());
  for (const auto& p : c) out.push_back((p - sc.mean) / std::max(sc.radius, 1e-9));
  return out;
}

VerifyCost verify_match(const Vec2* s, std::size_t n, const std::vector<Vec2>& template_unit,
                        double template_radius, double max_gain, double tail_fraction) {
  VerifyCost out;
  const std::size_t m = template_unit.size();
  if (n == 0 || m == 0) return out;
  const CurveScale sc = curve_scale(s, n);
  const double rt = std::max(template_radius, 1e-9);
  // Amplitude ratio clamped: idle noise is not blown up to the template's size.
  const double ratio = std::clamp(sc.radius / rt, 1.0 / max_gain, max_gain);
  std::vector<Vec2> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) v.push_back((s[i] - sc.mean) / (rt * ratio));
  const auto tail_begin = tail_fraction > 0.0
                              ? static_cast<std::size_t>(std::floor(static_cast<double>(m) * (1.0 - std::min(tail_fraction, 1.0))))
                              : m;
  out.cost = dtw_distance_tail(v.data(), n, template_unit.data(), m, tail_begin, &out.tail) / static_cast<double>(m);
  return out;
}

TriggerDetector::TriggerDetector(PcaProjection projection, std::vector<std::vector<Vec2>> curves,
                                 TriggerConfig cfg, double rate_hz)
    : proj_(std::move(projection)), cfg_(cfg), rate_hz_(rate_hz) {
  if (curves.empty()) curves.emplace_back();
  const std::size_t authored = curves.size();
  for (std::size_t k = 0; k < authored; ++k)
    for (double sc : cfg.time_scales) curves.push_back(time_scaled(curves[k], sc));
  // Velocity weight relative to the authored templates' RMS velocity (w dimensionless).
  const bool vel = cfg.velocity_weight > 0.0;
  double vw = 0.0;
  if (vel) {
    double ss = 0.0;
    std::size_t cnt = 0;
    for (std::size_t k = 0; k < authored; ++k)
      for (const auto& v : curve_velocity(curves[k], rate_hz, cfg.velocity_lag)) { ss += v.squaredNorm(); ++cnt; }
    const double vspread = cnt ? std::sqrt(ss / static_cast<double>(cnt)) : 0.0;
    vw = cfg.velocity_weight * std::max(proj_.spread, 1e-3) / std::max(vspread, 1e-6);
    recent_.assign(static_cast<std::size_t>(cfg.velocity_lag), Vec2::Zero());
  }
  vw_ = vw;
  if (cfg.plane_max_out > 0.0) plane_ = plane_projector(proj_.p);
  for (const auto& c : curves) templates_.push_back(make_template(c));
  authored_ = templates_.size();
  if (cfg.tail_from_templates > 0.0) learn_tail_limits(curves);
  if (cfg.adapt_max > 0) templates_.reserve(authored_ + static_cast<std::size_t>(cfg.adapt_max));
  if (cfg.relative_ratio > 0.0) {
    const auto cap = static_cast<std::size_t>(std::max(1.0, std::round(cfg.relative_window_s * rate_hz)));
    baseline_ = ScoreBaseline(cap);
    baseline_min_ = (cap + 1) / 2;
    baseline_skip_ = templates_.front().spring.size();
    for (std::size_t k = 0; k < authored_; ++k) baseline_skip_ = std::min(baseline_skip_, templates_[k].spring.size());
  }
}

void TriggerDetector::learn_tail_limits(const std::vector<std::vector<Vec2>>& curves) {
  // Feed every other authored curve through a copy of template k's SPRING column; the tail cost
  // of the best match ending at that curve's last sample is how differently it ends.
  const bool vel = !recent_.empty();
  for (std::size_t k = 0; k < templates_.size(); ++k) {
    double worst = 0.0;
    for (std::size_t j = 0; j < curves.size(); ++j) {
      if (j == k || curves[j].empty()) continue;
      Spring sp = templates_[k].spring;
      sp.reset();
      const auto dv = vel ? curve_velocity(curves[j], rate_hz_, cfg_.velocity_lag) : std::vector<Vec2>{};
      for (std::size_t i = 0; i < curves[j].size(); ++i) {
        if (vel) sp.push(curves[j][i], dv[i]);
        else sp.push(curves[j][i]);
      }
      worst = std::max(worst, sp.tail_mean_cost());
    }
    templates_[k].tail_limit = std::max(templates_[k].tail_limit, cfg_.tail_from_templates * worst);
  }
}

double TriggerDetector::acceptance_level(double best_score, double t) const {
  // T depends on the baseline and the expected windows only; the baseline is queried only when
  // some template scores below S_max (otherwise it cannot matter), so a stream far from the
  // gesture costs no quantile query.
  double level = 1.0;
  if (cfg_.relative_ratio > 0.0 && best_score < cfg_.relative_max_score && baseline_.size() >= baseline_min_)
    level = std::max(1.0, std::min(cfg_.relative_max_score, cfg_.relative_ratio * baseline_.quantile(cfg_.relative_quantile)));
  if (cfg_.expect_max_score > 0.0 && best_score < cfg_.expect_max_score && in_expected_window(t))
    level = std::max(level, cfg_.expect_max_score);
  return level;
}

void TriggerDetector::expect(double period_s, double anchor_t) {
  expect_period_ = std::isfinite(period_s) && period_s > 0.0 ? period_s : 0.0;
  expect_base_period_ = expect_period_;
  expect_anchor_ = anchor_t;
}

void TriggerDetector::track_tempo(double match_end) {
  if (cfg_.expect_tempo_gain > 0.0 && std::isfinite(expect_anchor_)) {
    const double x = (match_end - expect_anchor_) / expect_period_;
    const double k = std::round(x);
    if (k >= 1.0 && k <= static_cast<double>(cfg_.expect_cycles) && std::abs(x - k) <= 0.35) {
      const double g = cfg_.expect_tempo_gain;
      expect_period_ = std::clamp((1.0 - g) * expect_period_ + g * (match_end - expect_anchor_) / k,
                                  0.5 * expect_base_period_, 2.0 * expect_base_period_);
    }
  }
  expect_anchor_ = match_end;
}

bool TriggerDetector::in_expected_window(double t) const {
  if (!(expect_period_ > 0.0) || !std::isfinite(expect_anchor_)) return false;
  const double x = (t - expect_anchor_) / expect_period_;
  const double k = std::round(x);
  return k >= 1.0 && k <= static_cast<double>(cfg_.expect_cycles) && std::abs(x - k) <= cfg_.expect_tolerance;
}

TriggerDetector::Template TriggerDetector::make_template(std::vector<Vec2> c) const {
  return make_template(std::move(c), proj_.spread, vw_);
}

TriggerDetector::Template TriggerDetector::make_template(std::vector<Vec2> c, double spread, double vw) const {
  const bool vel = cfg_.velocity_weight > 0.0;
  const double scale = 1.0 + (vel ? cfg_.velocity_weight : 0.0);
  const std::size_t n = c.size();
  const double eps = scale * trigger_threshold(cfg_, n, spread);
  const double tail = cfg_.tail_factor * (cfg_.velocity_tail_positions ? eps / scale : eps) /
                      static_cast<double>(std::max<std::size_t>(n, 1));
  auto velocity = vel ? curve_velocity(c, rate_hz_, cfg_.velocity_lag) : std::vector<Vec2>{};
  std::vector<Vec2> unit;
  double radius = 0.0;
  if (cfg_.verify_max_score > 0.0) {
    radius = curve_scale(c.data(), c.size()).radius;
    unit = normalised_curve(c);
  }
  Spring sp(std::move(c), cfg_.tail_fraction, cfg_.max_speedup - 1);
  if (vel) sp.set_velocity(std::move(velocity), vw, cfg_.velocity_tail_positions);
  return {std::move(sp), eps, static_cast<double>(n) / rate_hz_, tail, std::move(unit), radius};
}

void TriggerDetector::adopt(std::int64_t start, std::int64_t end) {
  if (start < 0 || end < start || static_cast<std::size_t>(end) >= frames_.size()) return;
  std::vector<Vec2> c(frames_.begin() + start, frames_.begin() + end + 1);
  if (c.size() < 4) return;
  auto tp = make_template(std::move(c));
  tp.eps *= cfg_.adapt_eps_factor;
  const auto cap = static_cast<std::size_t>(cfg_.adapt_max);
  if (adapted_count() < cap) {
    templates_.push_back(std::move(tp));
  } else {
    templates_[authored_ + adapt_next_] = std::move(tp);
    adapt_next_ = (adapt_next_ + 1) % cap;
  }
}

void TriggerDetector::add_template(std::vector<Vec2> curve, double eps_factor) {
  if (curve.size() < 2) return;
  auto tp = make_template(std::move(curve));
  tp.eps *= eps_factor;  // the whole path and the end gate alike
  tp.tail_limit *= eps_factor;
  templates_.insert(templates_.begin() + static_cast<std::ptrdiff_t>(authored_), std::move(tp));
  ++authored_;
}

void TriggerDetector::add_template(PcaProjection projection, std::vector<Vec2> curve, double eps_factor) {
  if (curve.size() < 2) return;
  double vw = 0.0;
  if (cfg_.velocity_weight > 0.0) {  // relative to this curve's own RMS velocity, as in the constructor
    double ss = 0.0;
    const auto vel = curve_velocity(curve, rate_hz_, cfg_.velocity_lag);
    for (const auto& v : vel) ss += v.squaredNorm();
    const double vspread = vel.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(vel.size()));
    vw = cfg_.velocity_weight * std::max(projection.spread, 1e-3) / std::max(vspread, 1e-6);
  }
  auto tp = make_template(std::move(curve), projection.spread, vw);
  tp.eps *= eps_factor;
  tp.tail_limit *= eps_factor;
  planes_.push_back({std::move(projection), std::vector<Vec2>(recent_.size(), Vec2::Zero()), Vec2::Zero(), Vec2::Zero()});
  tp.plane = planes_.size();
  templates_.insert(templates_.begin() + static_cast<std::ptrdiff_t>(authored_), std::move(tp));
  ++authored_;
}

void TriggerDetector::set_spatial_check(std::vector<std::vector<Vec9>> performances, double factor) {
  spatial_.clear();
  spatial_ref_ = 0.0;
  if (!(factor > 0.0) || performances.size() < 2) return;
  for (std::size_t j = 0; j < performances.size(); ++j) {
    double nearest = kInf;
    for (std::size_t q = 0; q < performances.size(); ++q)
      if (q != j && !performances[j].empty() && !performances[q].empty())
        nearest = std::min(nearest, dtw_distance(performances[j], performances[q]) /
                                        static_cast<double>(performances[j].size() + performances[q].size()));
    if (std::isfinite(nearest)) spatial_ref_ = std::max(spatial_ref_, nearest);
  }
  spatial_ = std::move(performances);
  spatial_factor_ = factor;
}

void TriggerDetector::set_spatial_check(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& performances,
                                        double factor) {
  std::vector<std::vector<Vec9>> frames;
  for (const auto& m : performances) {
    std::vector<Vec9> c(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.cols(); ++i) c[static_cast<std::size_t>(i)] = m.col(i);
    frames.push_back(std::move(c));
  }
  set_spatial_check(std::move(frames), factor);
}

bool TriggerDetector::spatial_ok(std::int64_t start, std::int64_t end) const {
  if (spatial_.empty()) return true;
  const auto e = std::clamp<std::int64_t>(end, 0, static_cast<std::int64_t>(frames9_.size()) - 1);
  const auto b = std::clamp<std::int64_t>(start, 0, e);
  const std::vector<Vec9> stretch(frames9_.begin() + b, frames9_.begin() + e + 1);
  double nearest = kInf;
  for (const auto& c : spatial_)
    if (!c.empty()) nearest = std::min(nearest, dtw_distance(stretch, c) / static_cast<double>(stretch.size() + c.size()));
  return nearest <= spatial_factor_ * spatial_ref_;
}

void TriggerDetector::clear_adapted() {
  templates_.erase(templates_.begin() + static_cast<std::ptrdiff_t>(authored_), templates_.end());
  adapt_next_ = 0;
}

namespace {
/// Velocity over a ring of the last L frames (L = ring size), `seen` frames pushed before x; the
/// oldest is at seen % L. Before L frames were seen the velocity is 0. Stores x in the ring.
Vec2 ring_velocity(std::vector<Vec2>& ring, std::size_t seen, const Vec2& x, double rate_hz) {
  const std::size_t L = ring.size(), slot = seen % L;
  const Vec2 v = seen >= L ? Vec2((x - ring[slot]) * (rate_hz / static_cast<double>(L))) : Vec2(Vec2::Zero());
  ring[slot] = x;
  return v;
}
}  // namespace

Vec2 TriggerDetector::stream_velocity(const Vec2& x) {
  return ring_velocity(recent_, recent_n_++, x, rate_hz_);
}

void TriggerDetector::rearm_with_overlap(std::int64_t start, std::int64_t end) {
  // Keep the last rearm_overlap of the fired match [start, end] and every frame after it.
  const auto keep = static_cast<std::int64_t>(std::floor(cfg_.rearm_overlap * static_cast<double>(end - start + 1)));
  const auto from = static_cast<std::size_t>(std::clamp<std::int64_t>(end + 1 - keep, 0, static_cast<std::int64_t>(times_.size())));
  // ... and the next match must end at least as long after the fired one as it may reuse of it.
  const double fired_len = times_[static_cast<std::size_t>(end)] - times_[static_cast<std::size_t>(start)] + 1.0 / rate_hz_;
  const double until = times_[static_cast<std::size_t>(end)] + cfg_.rearm_overlap * fired_len;
  std::vector<double> t(times_.begin() + static_cast<std::ptrdiff_t>(from), times_.end());
  std::vector<Vec2> x(frames_.begin() + static_cast<std::ptrdiff_t>(from), frames_.end());
  std::vector<Vec2> dx;
  if (!velocities_.empty()) dx.assign(velocities_.begin() + static_cast<std::ptrdiff_t>(from), velocities_.end());
  reset();
  times_ = std::move(t);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (auto& tp : templates_) {
      if (dx.empty()) tp.spring.push(x[i]);
      else tp.spring.push(x[i], dx[i]);
    }
  }
  frames_ = std::move(x);
  velocities_ = std::move(dx);
  rearm_until_ = until;
}

void TriggerDetector::reset() {
  for (auto& tp : templates_) tp.spring.reset();
  times_.clear();
  frames_.clear();
  frames9_.clear();
  velocities_.clear();
  cum_out_.clear();
  cum_all_.clear();
  rearm_until_ = -kInf;
  cand_.reset();
  near_.reset();
  prev_near_score_ = kInf;
  near_blocked_ = false;
  last_d_ = last_score_ = 0.0;
}

double off_plane_share(const PcaProjection& projection, const Eigen::Matrix<double, 9, Eigen::Dynamic>& frames) {
  const auto q = plane_projector(projection.p);
  double all = 0.0, out = 0.0;
  for (Eigen::Index i = 1; i < frames.cols(); ++i) {
    const Vec9 d = frames.col(i) - frames.col(i - 1);
    all += d.squaredNorm();
    out += (d - q * d).squaredNorm();
  }
  return all > 1e-12 ? out / all : 0.0;
}

void TriggerDetector::track_plane(const Vec9& v) {
  const Vec9 d = prev_v_ ? Vec9(v - *prev_v_) : Vec9::Zero();
  prev_v_ = v;
  const double all = d.squaredNorm(), out = (d - plane_ * d).squaredNorm();
  cum_all_.push_back((cum_all_.empty() ? 0.0 : cum_all_.back()) + all);
  cum_out_.push_back((cum_out_.empty() ? 0.0 : cum_out_.back()) + out);
}

double TriggerDetector::off_plane_fraction(std::int64_t start, std::int64_t end) const {
  if (cum_all_.empty()) return 0.0;
  const auto e = static_cast<std::size_t>(std::clamp<std::int64_t>(end, 0, static_cast<std::int64_t>(cum_all_.size()) - 1));
  const auto s = static_cast<std::size_t>(std::clamp<std::int64_t>(start, 0, static_cast<std::int64_t>(e)));
  // The displacements of frames start+1..end: the step into the first frame is the motion before the match.
  const double all = cum_all_[e] - cum_all_[s], out = cum_out_[e] - cum_out_[s];
  return all > 1e-12 ? out / all : 0.0;
}

std::optional<Detection> TriggerDetector::push(double t, const Vec9& v) {
  times_.push_back(t);
  if (!spatial_.empty()) frames9_.push_back(v);
  if (cfg_.plane_max_out > 0.0) track_plane(v);
  const Vec2 x = proj_.project(v);
  if (cfg_.adapt_max > 0 || cfg_.verify_max_score > 0.0 || cfg_.rearm_overlap > 0.0) frames_.push_back(x);
  const std::size_t seen = recent_n_;  // frames before this one (the planes' velocity rings too)
  for (auto& pl : planes_) {
    pl.x = pl.projection.project(v);
    if (!pl.recent.empty()) pl.dx = ring_velocity(pl.recent, seen, pl.x, rate_hz_);
  }
  if (recent_.empty()) {
    for (auto& tp : templates_) tp.spring.push(tp.plane ? planes_[tp.plane - 1].x : x);
  } else {
    const Vec2 dx = stream_velocity(x);
    if (cfg_.rearm_overlap > 0.0) velocities_.push_back(dx);
    for (auto& tp : templates_)
      if (tp.plane) tp.spring.push(planes_[tp.plane - 1].x, planes_[tp.plane - 1].dx);
      else tp.spring.push(x, dx);
  }
  auto det = decide(t);
  if (det) {  // re-arm; last_distance()/last_score() still describe this push
    if (cfg_.adapt_max > 0 && !last_verified_ && cand_score_ <= cfg_.adapt_confidence &&
        (!cfg_.adapt_authored_only || cand_template_ < authored_))
      adopt(cand_start_, cand_end_);
    if (expect_period_ > 0.0) track_tempo(det->match_end);
    const double d = last_d_, sc = last_score_;
    if (cfg_.rearm_overlap > 0.0 && !last_verified_) rearm_with_overlap(cand_start_, cand_end_);
    else reset();
    last_d_ = d;
    last_score_ = sc;
  }
  return det;
}

std::optional<Detection> TriggerDetector::decide(double t) {
  // Best admissible template: below its eps, end gate passed, plausible match duration.
  // Relative and expected-time acceptance (TriggerConfig::relative_ratio, expect_max_score) raise
  // the level from 1 to T, for the score and the end gate alike.
  double best = kInf;
  std::size_t best_k = 0;
  last_score_ = kInf;
  last_gate_ = Gate::None;
  double gated_score = kInf;
  last_verified_ = false;
  const bool verify = cfg_.verify_max_score > 0.0;
  double near = kInf;  // verification: best score in [level, S) that passes the duration gates
  std::size_t near_k = 0;
  for (const auto& tp : templates_) {
    const double d = tp.spring.distance();
    if (d / tp.eps < last_score_) { last_score_ = d / tp.eps; last_d_ = d; }
  }
  const double level = acceptance_level(last_score_, t);
  last_accept_ = level;
  // After use (B is of the preceding window). The first n_min frames after a re-arm are left out:
  // no match of template length exists yet and their scores are inflated.
  if (cfg_.relative_ratio > 0.0 && times_.size() > baseline_skip_) baseline_.push(last_score_);
  for (std::size_t k = 0; k < templates_.size(); ++k) {
    const auto& tp = templates_[k];
    const double score = tp.spring.distance() / tp.eps;
    const bool near_miss = verify && score >= level && score < cfg_.verify_max_score && score < near;
    if (!near_miss && (!(score < level) || score >= best)) continue;
    const double len = t - times_[static_cast<std::size_t>(tp.spring.match_start())] + 1.0 / rate_hz_;
    if (near_miss) {  // second chance: the duration gates only (the end gate is the verifier's)
      if (len >= cfg_.min_duration_ratio * tp.duration && len <= cfg_.max_duration_ratio * tp.duration) {
        near = score;
        near_k = k;
      }
      continue;
    }
    Gate g = Gate::None;
    if (cfg_.tail_fraction > 0.0 && tp.spring.tail_mean_cost() > level * tp.tail_limit) g = Gate::Tail;
    else if (len < cfg_.min_duration_ratio * tp.duration) g = Gate::TooShort;
    else if (len > cfg_.max_duration_ratio * tp.duration) g = Gate::TooLong;
    else if (cfg_.plane_max_out > 0.0 && off_plane_fraction(tp.spring.match_start(), tp.spring.now()) >
                                             (cfg_.plane_relative ? plane_ref_ : 0.0) + cfg_.plane_max_out)
      g = Gate::OffPlane;
    if (g != Gate::None) {
      if (score < gated_score) { gated_score = score; last_gate_ = g; }
      continue;
    }
    best = score;
    best_k = k;
  }
  if (best <= gated_score) last_gate_ = Gate::None;
  bool take = best < level && (!cand_ || best < (1.0 - cfg_.confirm_min_gain) * cand_score_) && t >= rearm_until_;
  if (take && !spatial_ok(templates_[best_k].spring.match_start(), templates_[best_k].spring.now())) {
    take = false;  // the match is the gesture's shadow on the plane, not the gesture
    ++spatial_rejections_;
    last_gate_ = Gate::Spatial;
  }
  if (take) {
    const auto& sp = templates_[best_k].spring;
    cand_ = Detection{t, t, times_[static_cast<std::size_t>(sp.match_start())], sp.distance(), best};
    cand_score_ = best;
    cand_template_ = best_k;
    cand_end_ = sp.now();
    cand_start_ = sp.match_start();
    if (cfg_.plane_max_out > 0.0) cand_->off_plane = off_plane_fraction(cand_start_, cand_end_);
  }
  if (verify) {
    if (cand_) near_.reset();  // the plain rule has a candidate: it decides
    else track_near_miss(t, near, near_k);
    if (!cand_) return verify_near_miss(t);
  }
  if (!cand_) return std::nullopt;
  double wait = cand_score_ >= 1.0 ? std::max(cfg_.confirm_s, cfg_.relative_confirm_s) : cfg_.confirm_s;
  if (cfg_.confirm_score_ref > 0.0 && cand_score_ < cfg_.confirm_score_ref)
    wait *= cand_score_ / cfg_.confirm_score_ref;
  bool confirmed = (t - cand_->match_end) >= wait - 1e-9;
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

void TriggerDetector::track_near_miss(double t, double score, std::size_t k) {
  // A new minimum starts only on a falling score after a rejected one (one check per minimum).
  if (score < prev_near_score_) near_blocked_ = false;
  prev_near_score_ = score;
  if (near_blocked_ || !(score < kInf) || (near_ && score >= near_score_)) return;
  const auto& sp = templates_[k].spring;
  near_ = Detection{t, t, times_[static_cast<std::size_t>(sp.match_start())], sp.distance(), score};
  near_score_ = score;
  near_template_ = k;
  near_start_ = sp.match_start();
  near_end_ = sp.now();
}

std::optional<Detection> TriggerDetector::verify_near_miss(double t) {
  if (!near_ || (t - near_->match_end) < std::max(cfg_.confirm_s, cfg_.verify_confirm_s) - 1e-9) return std::nullopt;
  // Once per minimum: the stretch SPRING matched, against every template.
  const Vec2* s = frames_.data() + near_start_;
  const auto n = static_cast<std::size_t>(near_end_ - near_start_ + 1);
  ++verify_count_;
  last_verify_ = VerifyCost{};
  bool pass = false;
  for (const auto& tp : templates_) {
    const VerifyCost c = verify_match(s, n, tp.unit, tp.radius, cfg_.verify_max_gain, cfg_.tail_fraction);
    pass = pass || (c.cost <= cfg_.verify_a && (cfg_.tail_fraction <= 0.0 || c.tail <= cfg_.tail_factor * cfg_.verify_a));
    if (c.cost < last_verify_.cost) last_verify_ = c;
  }
  Detection out = *near_;
  near_.reset();
  if (!pass) {
    near_blocked_ = true;
    return std::nullopt;
  }
  out.time = t;
  cand_score_ = near_score_;
  cand_template_ = near_template_;
  last_verified_ = true;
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
  if (d < eps_ && (!cand_ || d < cand_->distance)) cand_ = Detection{t, t, t, d, d / eps_};
  if (cand_ && (t - cand_->match_end) >= cfg_.confirm_s - 1e-9) {
    Detection out = *cand_;
    out.time = t;
    reset();
    return out;
  }
  return std::nullopt;
}

}  // namespace hrc::collaboration
