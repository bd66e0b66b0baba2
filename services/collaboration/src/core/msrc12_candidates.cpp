#include "core/msrc12_candidates.hpp"

#include <algorithm>
#include <cmath>

#include "core/msrc12.hpp"

namespace hrc::collaboration {

std::vector<Msrc12Candidate> msrc12_candidates(const std::vector<double>& t, const std::vector<double>& score,
                                               const std::vector<double>& firings, double window_s,
                                               double min_score, double max_score, std::size_t half) {
  std::vector<Msrc12Candidate> out;
  const std::size_t n = std::min(t.size(), score.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double s = score[i];
    if (!std::isfinite(s) || s < min_score || s >= max_score) continue;
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(n - 1, i + half);
    bool minimum = true;
    for (std::size_t j = lo; j <= hi && minimum; ++j)
      if (j != i && std::isfinite(score[j]) && (score[j] < s || (score[j] == s && j < i))) minimum = false;
    if (!minimum) continue;
    const bool near_firing = std::any_of(firings.begin(), firings.end(), [&](double f) { return std::abs(f - t[i]) <= window_s; });
    if (!near_firing) out.push_back({t[i], s});
  }
  return out;
}

Msrc12Acceptance msrc12_accept_candidates(const std::vector<double>& firings, const std::vector<Msrc12Candidate>& cands,
                                          const std::vector<double>& action_points, double max_score, double window_s) {
  std::vector<double> det = firings;
  double last_added = -1e300;
  for (const auto& c : cands) {  // time order
    if (c.score >= max_score || c.t - last_added <= window_s) continue;
    last_added = c.t;
    det.push_back(last_added);
  }
  std::sort(det.begin(), det.end());
  Msrc12PairResult r;
  match_msrc12_detections(det, action_points, window_s, r);
  return {r.matched, r.false_detections};
}

}  // namespace hrc::collaboration
