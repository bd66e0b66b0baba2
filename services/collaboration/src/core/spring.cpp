#include "core/spring.hpp"

#include <algorithm>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Spring::Spring(std::vector<Vec2> templ) : y_(std::move(templ)) { reset(); }

void Spring::reset() {
  d_.assign(y_.size(), kInf);
  s_.assign(y_.size(), 0);
  t_ = 0;
}

double Spring::push(const Vec2& x) {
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

bool Spring::can_improve(double dmin, std::int64_t te) const {
  for (std::size_t i = 0; i < d_.size(); ++i)
    if (d_[i] < dmin && s_[i] <= te) return true;
  return false;
}

}  // namespace hrc::collaboration
