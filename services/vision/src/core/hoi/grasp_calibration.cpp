#include "hoi/grasp_calibration.hpp"

#include <cmath>
#include <stdexcept>

#include "hoi/grasp_classifier.hpp"
#include "hoi/grasp_stream.hpp"

namespace hrc::vision {

TailSplit tail_split(const std::vector<std::string>& recording_of_frame, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("calibration fraction " + std::to_string(fraction) + ": expected a number in [0, 1]");
  }
  TailSplit s;
  for (const auto& r : split_recordings(recording_of_frame)) {
    const std::size_t n = r.end - r.begin;
    const auto k = static_cast<std::size_t>(std::llround(fraction * static_cast<double>(n)));
    for (std::size_t i = r.begin; i < r.end; ++i) (i < r.end - k ? s.train : s.calib).push_back(i);
  }
  return s;
}

std::vector<std::vector<float>> window_means(const std::vector<std::vector<float>>& logits,
                                             const std::vector<std::string>& segment_of_row, const GraspWindow& window,
                                             GraspWindowMean mean) {
  if (segment_of_row.size() != logits.size()) {
    throw std::invalid_argument("window_means: " + std::to_string(logits.size()) + " logit rows but " +
                                std::to_string(segment_of_row.size()) + " segment ids");
  }
  GraspSmoother smoother(window, mean);
  std::vector<std::vector<float>> out;
  out.reserve(logits.size());
  for (std::size_t i = 0; i < logits.size(); ++i) {
    if (i == 0 || segment_of_row[i] != segment_of_row[i - 1]) smoother.reset();
    out.push_back(smoother.push(logits[i]));
  }
  return out;
}

}  // namespace hrc::vision
