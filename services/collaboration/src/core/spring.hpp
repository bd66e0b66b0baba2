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
  /// tail_fraction > 0 also tracks the cost of the best path over the last tail_fraction of the
  /// template (tail_cost() / tail_length()), so a detector can demand that the gesture's end matches.
  /// max_up_run >= 0 limits the template samples a path may consume within one stream sample to
  /// 1 + max_up_run (at most max_up_run consecutive vertical steps), i.e. a match can be at most
  /// (1 + max_up_run)x faster than the template; a slope constraint in the spirit of Sakoe & Chiba
  /// (1978), kept exact by splitting each cell by its current vertical run. -1 = unconstrained.
  explicit Spring(std::vector<Vec2> templ, double tail_fraction = 0.0, int max_up_run = -1);

  /// Forgets the stream; the next push starts a fresh match.
  void reset();
  /// Adds one sample; returns d(t, m), the best subsequence distance ending now.
  double push(const Vec2& x);
  /// Same with a velocity channel (after set_velocity): local cost |x - y_i| + w |dx - dy_i|
  /// (derivative features alongside positions). Without set_velocity it equals push(x).
  double push(const Vec2& x, const Vec2& dx);
  /// Template velocities dy_i (one per template sample) and their weight w > 0; a size mismatch
  /// or w <= 0 turns the channel off.
  /// tail_positions_only: the tail cost (end gate) uses |x - y_i| alone.
  void set_velocity(std::vector<Vec2> template_velocity, double weight, bool tail_positions_only = false);
  bool has_velocity() const { return !yv_.empty(); }

  double distance() const { return d_.empty() ? 0.0 : d_.back(); }
  /// Stream index (0-based, counting pushes since reset) where the best match ending now starts.
  std::int64_t match_start() const { return s_.empty() ? 0 : s_.back(); }
  /// Index of the last pushed sample.
  std::int64_t now() const { return t_ - 1; }
  /// SPRING's report test: true if some warping path still alive could end a match better than
  /// dmin that overlaps a candidate ending at stream index te.
  bool can_improve(double dmin, std::int64_t te) const;
  std::size_t size() const { return y_.size(); }
  /// Mean local cost of the best path ending now over the template tail (0 if no tail tracked).
  double tail_mean_cost() const { return tn_.empty() || tn_.back() == 0 ? 0.0 : tc_.back() / tn_.back(); }

 private:
  template <class Cost> double push_plain(const Cost& local_cost);
  template <class Cost, class TailCost> double push_with_tail(const Cost& local_cost, const TailCost& tail_cost);
  template <class Cost, class TailCost> double push_constrained(const Cost& local_cost, const TailCost& tail_cost);
  std::vector<Vec2> y_;
  std::vector<Vec2> yv_;  // template velocities (empty: no velocity channel)
  double wv_{0.0};
  bool tail_positions_{false};
  std::vector<double> c_;    // local costs of the current sample (velocity mode)
  std::vector<double> soa_;  // velocity mode: template x, y, dx, dy as four arrays of m
  std::vector<double> d_;        // d(t, i), i = 1..m (index i-1)
  std::vector<std::int64_t> s_;  // start index of the path reaching (t, i)
  std::size_t tail_begin_{0};    // first template index of the tail
  std::vector<double> tc_, tn_;  // tail cost and tail cell count along the path reaching (t, i)
  std::int64_t t_{0};
  // Slope-constrained mode: state (i, u), u = vertical steps just taken, at [u * m + i];
  // d_, s_, tc_, tn_ then hold the best state of each cell.
  int max_up_{-1};
  std::vector<double> du_, tcu_, tnu_;
  std::vector<std::int64_t> su_;
};

}  // namespace hrc::collaboration
