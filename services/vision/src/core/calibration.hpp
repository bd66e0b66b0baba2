#pragma once
/// @file calibration.hpp
/// Per-class logit thresholds from a calibration set (Baptista et al. 2024, §3.1 and §4.2).

#include <vector>

#include "hrc/ml/thresholds.hpp"

namespace hrc::vision {

/// For each class c: positives are the logit c of samples of class c that the arg-max assigns to c;
/// negatives are the logit c of samples of other classes or of negative data (truth < 0) that the
/// arg-max assigns to c. Returns the precision-maximising threshold with recall >= min_recall.
[[nodiscard]] std::vector<hrc::ml::ThresholdChoice> calibrate_thresholds(const std::vector<std::vector<float>>& logits,
                                                                         const std::vector<int>& truth,
                                                                         std::size_t classes, double min_recall);

/// Only the threshold values of calibrate_thresholds().
[[nodiscard]] std::vector<float> threshold_values(const std::vector<hrc::ml::ThresholdChoice>& choices);

}  // namespace hrc::vision
