#include "core/performance_locator.hpp"

#include <algorithm>
#include <cmath>

#include "core/spring.hpp"

namespace hrc::collaboration {

std::size_t teach_history_frames(const std::vector<std::vector<Vec2>>& curves, double rate_hz, double search_s) {
  std::size_t longest = 0;
  for (const auto& c : curves) longest = std::max(longest, c.size());
  return 4 * longest + static_cast<std::size_t>(std::ceil(search_s * rate_hz));
}

namespace {

/// RMS radius about the mean of points [b, e) from prefix sums of the points and squared norms.
double rms_radius(const std::vector<Vec2>& sum, const std::vector<double>& sq, std::size_t b, std::size_t e) {
  const double n = static_cast<double>(e - b);
  const Vec2 mean = (sum[e] - sum[b]) / n;
  return std::sqrt(std::max(0.0, (sq[e] - sq[b]) / n - mean.squaredNorm()));
}

/// Samples at the end of curve c[0, n) that stay within r of its last one (0 for n < 2).
std::size_t held_end(const Vec2* c, std::size_t n, double r) {
  std::size_t k = 0;
  while (k + 1 < n && (c[n - 2 - k] - c[n - 1]).norm() <= r) ++k;
  return k;
}

}  // namespace

double teach_score(double cost, const TriggerConfig& cfg, const PcaProjection& projection) {
  return cost / trigger_threshold(cfg, 1, projection.spread);
}

std::optional<LocatedPerformance> locate_performance(const PcaProjection& projection,
                                                     const std::vector<std::vector<Vec2>>& curves,
                                                     const std::vector<Vec9>& stream, std::size_t earliest_end,
                                                     double min_ratio, int max_speedup) {
  if (max_speedup <= 0) max_speedup = min_ratio > 0.0 ? static_cast<int>(std::ceil(1.0 / min_ratio - 1e-9)) : 1;
  max_speedup = std::max(1, max_speedup);
  std::vector<Vec2> projected, sum{Vec2::Zero()};  // the stream and its prefix sums (extent of a stretch)
  std::vector<double> sq{0.0};
  projected.reserve(stream.size());
  for (const auto& v : stream) {
    projected.push_back(projection.project(v));
    sum.push_back(sum.back() + projected.back());
    sq.push_back(sq.back() + projected.back().squaredNorm());
  }
  std::optional<LocatedPerformance> best;
  double best_radius = 0.0;       // of the best one's template
  const std::vector<Vec2>* best_curve = nullptr;
  for (const auto& c : curves) {
    if (c.empty()) continue;
    const double own = curve_scale(c.data(), c.size()).radius;
    Spring sp(c, 0.0, max_speedup - 1);
    const double n = static_cast<double>(c.size());
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const double d = sp.push(projected[j]) / n;
      const auto start = static_cast<std::size_t>(sp.match_start());
      if (j < earliest_end || static_cast<double>(j - start + 1) < min_ratio * n) continue;
      if (best && d >= best->cost) continue;
      const double extent = own > 1e-12 ? rms_radius(sum, sq, start, j + 1) / own : 1.0;
      if (extent < kTeachMinExtent) continue;  // a held pose, not a performance
      best = LocatedPerformance{start, j + 1, d, extent};
      best_radius = own;
      best_curve = &c;
    }
  }
  if (best) {  // cut the pose held after the performance, beyond what the template itself holds at its end
    const double r = kTeachHoldRadius * best_radius;
    const std::size_t own_hold = held_end(best_curve->data(), best_curve->size(), r);
    const std::size_t hold = held_end(projected.data() + best->begin, best->end - best->begin, r);
    if (hold > own_hold) best->end -= hold - own_hold;
  }
  return best;
}

}  // namespace hrc::collaboration
