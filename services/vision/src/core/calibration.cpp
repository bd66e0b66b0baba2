#include "calibration.hpp"

#include "hrc/ml/metrics.hpp"

namespace hrc::vision {

std::vector<hrc::ml::ThresholdChoice> calibrate_thresholds(const std::vector<std::vector<float>>& logits,
                                                           const std::vector<int>& truth, std::size_t classes,
                                                           double min_recall) {
  std::vector<std::vector<float>> pos(classes), neg(classes);
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const std::size_t k = hrc::ml::argmax(logits[i]);
    if (k >= classes) continue;
    (truth[i] == static_cast<int>(k) ? pos : neg)[k].push_back(logits[i][k]);
  }
  std::vector<hrc::ml::ThresholdChoice> out;
  for (std::size_t c = 0; c < classes; ++c) out.push_back(hrc::ml::select_threshold(pos[c], neg[c], min_recall));
  return out;
}

std::vector<float> threshold_values(const std::vector<hrc::ml::ThresholdChoice>& choices) {
  std::vector<float> v;
  for (const auto& c : choices) v.push_back(c.threshold);
  return v;
}

}  // namespace hrc::vision
