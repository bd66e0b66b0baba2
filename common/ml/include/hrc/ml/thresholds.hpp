#pragma once
/// @file thresholds.hpp
/// Per-class logit thresholds: the arg-max class is accepted only if its logit reaches the class
/// threshold, otherwise the sample is rejected ("none / unsure").
///
/// @par External documentation
/// Baptista et al. 2024, Robotics 13(7):107, §3.1 (gesture logits, thresholds chosen to maximise
/// the precision of each class on data containing no valid gesture) and §4.2 (object thresholds).

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace hrc::ml {

/// Arg-max class of logits, or nullopt if its logit is below thresholds[class].
/// An empty thresholds vector accepts every arg-max.
[[nodiscard]] std::optional<std::size_t> apply_thresholds(const std::vector<float>& logits,
                                                          const std::vector<float>& thresholds);

/// Precision and recall of "accept if logit >= threshold".
struct ThresholdChoice {
  float threshold{-std::numeric_limits<float>::infinity()};
  double precision{0.0};
  double recall{0.0};
};

/// Chooses the threshold that maximises precision while keeping recall >= min_recall.
/// @param positives logits of the class on samples of that class (predicted as that class);
/// @param negatives logits of the class on samples of other classes or of "none" data that the
///        arg-max assigns to that class. Ties keep the lowest threshold (the highest recall).
[[nodiscard]] ThresholdChoice select_threshold(std::vector<float> positives, const std::vector<float>& negatives,
                                               double min_recall);

}  // namespace hrc::ml
