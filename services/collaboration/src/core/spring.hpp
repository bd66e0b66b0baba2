#pragma once
/// @file spring.hpp
/// SPRING: streaming subsequence DTW, O(m) time and memory per incoming sample.
///
/// @par External documentation
/// Y. Sakurai, C. Faloutsos, M. Yamamuro, "Stream Monitoring under the Time Warping Distance",
/// ICDE 2007, doi:10.1109/ICDE.2007.368963.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// Keeps the star-padded DTW column d(t, 1..m) of the stream against a template y[1..m].
/// distance() after push(x_t) equals min over starts s of DTW(x[s..t], y).
class Spring {
 public:
  Spring() = default;
  explicit Spring(std::vector<Vec2> templ);

  /// Forgets the stream; the next push starts a fresh match.
  void reset();
  /// Adds one sample; returns d(t, m), the best subsequence distance ending now.
  double push(const Vec2& x);

  double distance() const { return d_.empty() ? 0.0 : d_.back(); }
  /// Stream index (0-based, counting pushes since reset) where the best match ending now starts.
  std::int64_t match_start() const { return s_.empty() ? 0 : s_.back(); }
  /// Index of the last pushed sample.
  std::int64_t now() const { return t_ - 1; }
  /// SPRING's report test: true if some warping path still alive could end a match better than
  /// dmin that overlaps a candidate ending at stream index te.
  bool can_improve(double dmin, std::int64_t te) const;
  std::size_t size() const { return y_.size(); }

 private:
  std::vector<Vec2> y_;
  std::vector<double> d_;        // d(t, i), i = 1..m (index i-1)
  std::vector<std::int64_t> s_;  // start index of the path reaching (t, i)
  std::int64_t t_{0};
};

}  // namespace hrc::collaboration
