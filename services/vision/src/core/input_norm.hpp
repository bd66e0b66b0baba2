#pragma once
/// @file input_norm.hpp
/// Per-session normalisation of a network's input (in the spirit of AdaBN, Li et al. 2016: the
/// network sees its inputs standardised by the statistics of the session it runs in). No libtorch.
///
/// InputNorm keeps running per-feature statistics (mean, population variance) of D features, starting
/// from a prior (the training statistics) that counts as `prior_weight` frames, so the first frames of
/// a new session are normalised by the training statistics and the session's own take over as frames
/// arrive. update() adds one frame (weighted Welford: exact for any order, no large sums);
/// apply() = (x - mean) / sqrt(var + eps) ("standard") or x - mean ("centre"); "off" passes x through.

#include <cstddef>
#include <string>
#include <vector>

namespace hrc::vision {

enum class InputNormMode { off, centre, standard };

/// Parses "off" / "centre" / "standard"; throws std::invalid_argument naming `what` and the allowed values.
[[nodiscard]] InputNormMode parse_input_norm_mode(const std::string& text, const std::string& what);
[[nodiscard]] std::string to_string(InputNormMode mode);

/// Mean and population variance of D features.
struct FeatureStats {
  std::vector<double> mean;
  std::vector<double> var;
};

/// Exact statistics of the rows (each of the same size D > 0; at least one row).
/// Throws std::invalid_argument for no rows or rows of different sizes.
[[nodiscard]] FeatureStats feature_stats(const std::vector<std::vector<float>>& rows);

class InputNorm {
 public:
  /// prior: the training statistics (mean and var of equal size D > 0, var >= 0); prior_weight >= 0
  /// frames (0 = the first frame's values alone); eps > 0. Throws std::invalid_argument naming the
  /// bad parameter.
  InputNorm(InputNormMode mode, FeatureStats prior, double prior_weight, double eps = kDefaultEps);

  /// Adds one frame of D features to the running statistics.
  void update(const std::vector<float>& x);
  /// The normalised frame (see the file comment); x must have D features.
  [[nodiscard]] std::vector<float> apply(const std::vector<float>& x) const;

  [[nodiscard]] InputNormMode mode() const { return mode_; }
  [[nodiscard]] std::size_t size() const { return mean_.size(); }
  [[nodiscard]] double weight() const { return weight_; }  ///< prior_weight + frames added
  [[nodiscard]] const std::vector<double>& mean() const { return mean_; }
  [[nodiscard]] std::vector<double> var() const;

  static constexpr double kDefaultEps = 1e-4;

 private:
  void check_size(const std::vector<float>& x, const char* what) const;
  InputNormMode mode_;
  double eps_;
  double weight_;
  std::vector<double> mean_;
  std::vector<double> m2_;  // weighted sum of squared deviations (= weight * var)
};

}  // namespace hrc::vision
