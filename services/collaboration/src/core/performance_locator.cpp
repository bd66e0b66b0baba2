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
  for (const auto& c : curves) {
    if (c.empty()) continue;
    const double own = curve_scale(c.data(), c.size()).radius, hold_r = kTeachHoldRadius * own;
    const std::size_t own_hold = held_end(c.data(), c.size(), hold_r);  // the template's own final pose
    Spring sp(c, 0.0, max_speedup - 1);
    const double n = static_cast<double>(c.size());
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const double d = sp.push(projected[j]) / n;
      const auto start = static_cast<std::size_t>(sp.match_start());
      if (j < earliest_end || (best && d >= best->cost)) continue;
      // The performance is the match without the pose held after it (beyond the template's own):
      // it must last min_ratio x the template and move kTeachMinExtent x as widely.
      const std::size_t hold = held_end(projected.data() + start, j + 1 - start, hold_r);
      const std::size_t end = j + 1 - (hold > own_hold ? hold - own_hold : 0);
      if (static_cast<double>(end - start) < min_ratio * n) continue;
      const double extent = own > 1e-12 ? rms_radius(sum, sq, start, end) / own : 1.0;
      if (extent < kTeachMinExtent) continue;  // a held pose, not a performance
      best = LocatedPerformance{start, end, d, extent, end > earliest_end};
    }
  }
  return best;
}

}  // namespace hrc::collaboration
