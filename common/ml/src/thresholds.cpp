#include "hrc/ml/thresholds.hpp"

#include <algorithm>

#include "hrc/ml/metrics.hpp"

namespace hrc::ml {

std::optional<std::size_t> apply_thresholds(const std::vector<float>& logits, const std::vector<float>& thresholds) {
  if (logits.empty()) return std::nullopt;
  const std::size_t k = argmax(logits);
  if (k < thresholds.size() && logits[k] < thresholds[k]) return std::nullopt;
  return k;
}

ThresholdChoice select_threshold(std::vector<float> positives, const std::vector<float>& negatives,
                                 double min_recall) {
  ThresholdChoice best;
  if (positives.empty()) return best;
  std::sort(positives.begin(), positives.end());
  const auto n_pos = static_cast<double>(positives.size());
  best.recall = 1.0;
  std::size_t neg_all = negatives.size();
  best.precision = n_pos / (n_pos + static_cast<double>(neg_all));
  best.threshold = positives.front();
  for (std::size_t i = 0; i < positives.size(); ++i) {
    const float t = positives[i];
    if (i > 0 && t == positives[i - 1]) continue;
    const double tp = n_pos - static_cast<double>(i);
    const double recall = tp / n_pos;
    if (recall < min_recall) break;
    const auto fp = static_cast<double>(std::count_if(negatives.begin(), negatives.end(), [t](float v) { return v >= t; }));
    const double precision = tp / (tp + fp);
    if (precision > best.precision) best = {t, precision, recall};
  }
  return best;
}

}  // namespace hrc::ml
