#include "core/spring.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Spring::Spring(std::vector<Vec2> templ, double tail_fraction, int max_up_run)
    : y_(std::move(templ)), max_up_(max_up_run) {
  const auto m = static_cast<double>(y_.size());
  tail_begin_ = tail_fraction > 0.0 ? static_cast<std::size_t>(std::floor(m * (1.0 - std::min(tail_fraction, 1.0))))
                                    : y_.size();
  reset();
}

void Spring::reset() {
  d_.assign(y_.size(), kInf);
  s_.assign(y_.size(), 0);
  if (tail_begin_ < y_.size() || max_up_ >= 0) {
    tc_.assign(y_.size(), 0.0);
    tn_.assign(y_.size(), 0.0);
  }
  if (max_up_ >= 0) {
    const std::size_t n = y_.size() * static_cast<std::size_t>(max_up_ + 1);
    du_.assign(n, kInf);
    su_.assign(n, 0);
    tcu_.assign(n, 0.0);
    tnu_.assign(n, 0.0);
  }
  t_ = 0;
}

double Spring::push(const Vec2& x) {
  const auto cost = [&](std::size_t i) { return (x - y_[i]).norm(); };
  const auto same = [](std::size_t, double local) { return local; };
  if (max_up_ >= 0) return push_constrained(cost, same);
  if (!tc_.empty()) return push_with_tail(cost, same);
  return push_plain(cost);
}

double Spring::push(const Vec2& x, const Vec2& dx) {
  if (yv_.empty()) return push(x);
  // Local costs first, over the template in structure-of-arrays form (Eigen packet sqrt), then
  // the recurrence.
  const auto m = static_cast<Eigen::Index>(y_.size());
  c_.resize(y_.size());
  using Arr = Eigen::Map<const Eigen::ArrayXd>;
  const Arr yx(soa_.data(), m), yy(soa_.data() + m, m), vx(soa_.data() + 2 * m, m), vy(soa_.data() + 3 * m, m);
  Eigen::Map<Eigen::ArrayXd>(c_.data(), m) =
      ((yx - x(0)).square() + (yy - x(1)).square()).sqrt() + wv_ * ((vx - dx(0)).square() + (vy - dx(1)).square()).sqrt();
  const double* c = c_.data();
  const auto cost = [c](std::size_t i) { return c[i]; };
  // End gate on positions only (tail_positions_): the tail cost leaves the velocity term out.
  const auto same = [](std::size_t, double local) { return local; };
  const double* yp = soa_.data();
  const double x0 = x(0), x1 = x(1);
  const auto pos = [yp, x0, x1, m](std::size_t i, double) {
    const double a0 = x0 - yp[i], a1 = x1 - yp[static_cast<std::size_t>(m) + i];
    return std::sqrt(a0 * a0 + a1 * a1);
  };
  if (max_up_ >= 0) return tail_positions_ ? push_constrained(cost, pos) : push_constrained(cost, same);
  if (!tc_.empty()) return tail_positions_ ? push_with_tail(cost, pos) : push_with_tail(cost, same);
  return push_plain(cost);
}

void Spring::set_velocity(std::vector<Vec2> template_velocity, double weight, bool tail_positions_only) {
  tail_positions_ = tail_positions_only;
  if (template_velocity.size() != y_.size() || !(weight > 0.0)) {
    yv_.clear();
    wv_ = 0.0;
    return;
  }
  yv_ = std::move(template_velocity);
  wv_ = weight;
  const std::size_t m = y_.size();
  soa_.resize(4 * m);
  for (std::size_t i = 0; i < m; ++i) {
    soa_[i] = y_[i](0);
    soa_[m + i] = y_[i](1);
    soa_[2 * m + i] = yv_[i](0);
    soa_[3 * m + i] = yv_[i](1);
  }
}

template <class Cost>
double Spring::push_plain(const Cost& local_cost) {
  // Column update in place: before the write, d_[i] holds d(t-1, i+1) and `diag` d(t-1, i).
  // d(t, 0) = 0 with start t (star padding), which lets a match begin at any sample.
  double diag = 0.0;
  std::int64_t diag_s = t_;
  double up = 0.0;  // d(t, i) of the previous template index in this column
  std::int64_t up_s = t_;
  const std::size_t m = y_.size();
  for (std::size_t i = 0; i < m; ++i) {
    const double left = d_[i];
    const std::int64_t left_s = s_[i];
    double best = diag;
    std::int64_t best_s = diag_s;
    if (left < best) { best = left; best_s = left_s; }
    if (up < best) { best = up; best_s = up_s; }
    const double cost = local_cost(i) + best;
    diag = left;
    diag_s = left_s;
    d_[i] = cost;
    s_[i] = best_s;
    up = cost;
    up_s = best_s;
  }
  ++t_;
  return distance();
}

template <class Cost, class TailCost>
double Spring::push_with_tail(const Cost& local_cost, const TailCost& tail_cost) {
  // Same recurrence as push(), carrying the tail cost/count of the chosen predecessor.
  double diag = 0.0, diag_tc = 0.0, diag_tn = 0.0;
  std::int64_t diag_s = t_;
  double up = 0.0, up_tc = 0.0, up_tn = 0.0;
  std::int64_t up_s = t_;
  for (std::size_t i = 0; i < y_.size(); ++i) {
    const double left = d_[i], left_tc = tc_[i], left_tn = tn_[i];
    const std::int64_t left_s = s_[i];
    double best = diag, btc = diag_tc, btn = diag_tn;
    std::int64_t best_s = diag_s;
    if (left < best) { best = left; best_s = left_s; btc = left_tc; btn = left_tn; }
    if (up < best) { best = up; best_s = up_s; btc = up_tc; btn = up_tn; }
    const double local = local_cost(i);
    if (i >= tail_begin_) { btc += tail_cost(i, local); btn += 1.0; }
    diag = left; diag_s = left_s; diag_tc = left_tc; diag_tn = left_tn;
    d_[i] = up = local + best;
    s_[i] = up_s = best_s;
    tc_[i] = up_tc = btc;
    tn_[i] = up_tn = btn;
  }
  ++t_;
  return distance();
}

template <class Cost, class TailCost>
double Spring::push_constrained(const Cost& local_cost, const TailCost& tail_cost) {
  // d(t, i, 0) = c(t, i) + min(best of cell (t-1, i-1), best of cell (t-1, i))   diagonal / horizontal
  // d(t, i, u) = c(t, i) + d(t, i-1, u-1), 1 <= u <= U                            vertical
  // Cell (t, -1) is the star padding (cost 0, start t), reachable only diagonally.
  const std::size_t m = y_.size();
  const auto U = static_cast<std::size_t>(max_up_);
  double diag = 0.0, diag_tc = 0.0, diag_tn = 0.0;  // best of cell (t-1, i-1), read before overwrite
  std::int64_t diag_s = t_;
  for (std::size_t i = 0; i < m; ++i) {
    const double local = local_cost(i);
    const double in_tail = i >= tail_begin_ ? 1.0 : 0.0;
    const double tail_local = in_tail > 0.0 ? tail_cost(i, local) : 0.0;
    const double left = d_[i], left_tc = tc_[i], left_tn = tn_[i];
    const std::int64_t left_s = s_[i];
    // Vertical states first, from the current column's i-1 (already updated; u descending).
    for (std::size_t u = U; u >= 1; --u) {
      const std::size_t k = u * m + i, p = (u - 1) * m + i - 1;
      if (i == 0) { du_[k] = kInf; continue; }
      du_[k] = du_[p] + local;
      su_[k] = su_[p];
      tcu_[k] = tcu_[p] + tail_local;
      tnu_[k] = tnu_[p] + in_tail;
    }
    const bool from_left = left < diag;
    du_[i] = local + (from_left ? left : diag);
    su_[i] = from_left ? left_s : diag_s;
    tcu_[i] = (from_left ? left_tc : diag_tc) + tail_local;
    tnu_[i] = (from_left ? left_tn : diag_tn) + in_tail;
    diag = left; diag_s = left_s; diag_tc = left_tc; diag_tn = left_tn;
    std::size_t b = i;  // best state of the cell
    for (std::size_t u = 1; u <= U; ++u)
      if (du_[u * m + i] < du_[b]) b = u * m + i;
    d_[i] = du_[b]; s_[i] = su_[b]; tc_[i] = tcu_[b]; tn_[i] = tnu_[b];
  }
  ++t_;
  return distance();
}

bool Spring::can_improve(double dmin, std::int64_t te) const {
  for (std::size_t k = 0; k < du_.size(); ++k)
    if (du_[k] < dmin && su_[k] <= te) return true;
  for (std::size_t i = 0; i < d_.size(); ++i)
    if (d_[i] < dmin && s_[i] <= te) return true;
  return false;
}

}  // namespace hrc::collaboration
