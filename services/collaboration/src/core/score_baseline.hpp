#pragma once
/// @file score_baseline.hpp
/// Causal sliding-window quantile of the trigger detector's own score (relative acceptance,
/// TriggerConfig::relative_ratio).
///
/// The window holds the last `capacity` scores as bin indices of a log-spaced histogram (96 bins
/// over [0.1, 100], 7.5 % wide), so push() is O(1) (one log, one ring slot, two counter updates)
/// and quantile() is O(bins), independent of the window length. The result is the geometric
/// centre of the bin holding the requested order statistic: within 3.7 % of the exact value for
/// scores inside the range, which is far below the grid spacing of the acceptance ratio it is
/// multiplied with. Scores outside the range fall into the end bins.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hrc::collaboration {

class ScoreBaseline {
 public:
  static constexpr int kBins = 96;
  static constexpr double kLo = 0.1, kHi = 100.0;

  /// Window of `capacity` samples (>= 1).
  explicit ScoreBaseline(std::size_t capacity = 1);
  /// Adds a score; the oldest one leaves the window once `capacity` are held. NaN counts as kHi.
  void push(double score);
  /// Forgets every sample.
  void clear();
  std::size_t size() const { return count_; }
  std::size_t capacity() const { return ring_.size(); }
  /// q-quantile (q in [0, 1]) of the scores in the window: the bin centre of the k-th smallest,
  /// k = max(1, ceil(q x size())); 0 when the window is empty.
  double quantile(double q) const;

  static int bin_of(double score);
  static double bin_centre(int bin);

 private:
  std::vector<std::uint8_t> ring_;
  std::size_t next_{0}, count_{0};
  std::array<std::uint32_t, kBins> hist_{};
};

}  // namespace hrc::collaboration
