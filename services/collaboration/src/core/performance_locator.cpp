#include "core/performance_locator.hpp"

#include <algorithm>
#include <cmath>

#include "core/spring.hpp"

namespace hrc::collaboration {

std::size_t teach_history_frames(const std::vector<std::vector<Vec2>>& curves, double rate_hz) {
  std::size_t longest = 0;
  for (const auto& c : curves) longest = std::max(longest, c.size());
  return 4 * longest + static_cast<std::size_t>(kTeachSearchSeconds * rate_hz);
}

double teach_score(double cost, const TriggerConfig& cfg, const PcaProjection& projection) {
  return cost / trigger_threshold(cfg, 1, projection.spread);
}

std::optional<LocatedPerformance> locate_performance(const PcaProjection& projection,
                                                     const std::vector<std::vector<Vec2>>& curves,
                                                     const std::vector<Vec9>& stream, std::size_t earliest_end,
                                                     double min_ratio, int max_speedup) {
  if (max_speedup <= 0) max_speedup = min_ratio > 0.0 ? static_cast<int>(std::ceil(1.0 / min_ratio - 1e-9)) : 1;
  max_speedup = std::max(1, max_speedup);
  std::optional<LocatedPerformance> best;
  for (const auto& c : curves) {
    if (c.empty()) continue;
    Spring sp(c, 0.0, max_speedup - 1);
    const double n = static_cast<double>(c.size());
    for (std::size_t j = 0; j < stream.size(); ++j) {
      const double d = sp.push(projection.project(stream[j])) / n;
      const auto start = static_cast<std::size_t>(sp.match_start());
      if (j < earliest_end || static_cast<double>(j - start + 1) < min_ratio * n) continue;
      if (!best || d < best->cost) best = LocatedPerformance{start, j + 1, d};
    }
  }
  return best;
}

}  // namespace hrc::collaboration
