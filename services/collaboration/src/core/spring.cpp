#include "core/spring.hpp"

#include <algorithm>
#include <cmath>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Spring::Spring(std::vector<Vec2> templ, double tail_fraction) : y_(std::move(templ)) {
  const auto m = static_cast<double>(y_.size());
  tail_begin_ = tail_fraction > 0.0 ? static_cast<std::size_t>(std::floor(m * (1.0 - std::min(tail_fraction, 1.0))))
                                    : y_.size();
  reset();
}

void Spring::reset() {
  d_.assign(y_.size(), kInf);
  s_.assign(y_.size(), 0);
  if (tail_begin_ < y_.size()) {
    tc_.assign(y_.size(), 0.0);
    tn_.assign(y_.size(), 0.0);
  }
  t_ = 0;
}

double Spring::push(const Vec2& x) {
  if (!tc_.empty()) return push_with_tail(x);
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
    const double cost = (x - y_[i]).norm() + best;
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

double Spring::push_with_tail(const Vec2& x) {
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
    const double local = (x - y_[i]).norm();
    if (i >= tail_begin_) { btc += local; btn += 1.0; }
    diag = left; diag_s = left_s; diag_tc = left_tc; diag_tn = left_tn;
    d_[i] = up = local + best;
    s_[i] = up_s = best_s;
    tc_[i] = up_tc = btc;
    tn_[i] = up_tn = btn;
  }
  ++t_;
  return distance();
}

bool Spring::can_improve(double dmin, std::int64_t te) const {
  for (std::size_t i = 0; i < d_.size(); ++i)
    if (d_[i] < dmin && s_[i] <= te) return true;
  return false;
}

}  // namespace hrc::collaboration
