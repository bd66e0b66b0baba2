#pragma once
/// @file progress_estimator.hpp
/// Algorithm 3 of GhostAR: online progress of a Synchronize group.
///
/// The live stream since activation is aligned by DTW (anchored at the group start, open end) to
/// every prefix f[1..i] of the projected group; progress = argmin_i d_i / sqrt(i) / n.
/// O(n) per frame. Optional monotonic output (a robot should not be driven backwards by noise).
///
/// @par External documentation
/// GhostAR, UIST 2019, doi:10.1145/3332165.3347902 (Alg. 3).

#include <vector>

#include "core/pca_projection.hpp"

namespace hrc::collaboration {

/// Progress estimation parameters.
struct ProgressConfig {
  bool monotonic{true};      ///< never report a lower progress than before
  double sqrt_exponent{0.5}; ///< normalisation d_i / i^e; the paper uses e = 0.5, [0, 1]
  /// > 0: alpha-beta tracking of the DTW progress (constant-tempo prediction, starting at the
  /// authored tempo) with this time constant as a fraction of the group length; 0 = off (paper).
  /// Damps frame-to-frame jumps of the argmin; a pause still stops the output after a lag. [0, 2]
  double smoothing{0.0};
};

Status validate(const ProgressConfig& cfg);

/// Online progress of one group.
class ProgressEstimator {
 public:
  ProgressEstimator(PcaProjection projection, std::vector<Vec2> curve, ProgressConfig cfg);
  /// Restarts the group. tempo: the alpha-beta tracker (smoothing > 0) starts predicting at
  /// tempo x the authored rate (e.g. the authored / the user's last duration of this group); a
  /// non-positive or non-finite tempo means 1. start: resume the group at this progress, [0, 1]
  /// (after a service restart): the alignment begins at sample round(start x n) instead of the
  /// group start, with d_i normalised by the samples matched since, and the output never lower.
  void reset(double tempo = 1.0, double start = 0.0);
  /// Feeds one frame; returns progress in (0, 1].
  double push(const Vec9& v);
  double progress() const { return progress_; }

 private:
  PcaProjection proj_;
  std::vector<Vec2> curve_;
  ProgressConfig cfg_;
  std::vector<double> prev_, cur_, norm_;
  std::size_t start_{0};  // template samples already matched when the alignment began
  double progress_{0.0};
  double track_p_{0.0}, track_v_{0.0};  // alpha-beta state: progress and progress per frame
};

}  // namespace hrc::collaboration
