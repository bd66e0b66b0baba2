#pragma once
/// @file grasp_calibration.hpp
/// Threshold calibration through the deployed grasp window: a contiguous calibration part at the end
/// of every recording, and the GraspSmoother means of its frames (the decision the service makes with
/// hoi.window = N), on which calibrate_thresholds() then chooses the per-class thresholds.

#include <cstddef>
#include <string>
#include <vector>

#include "hoi/grasp_classifier.hpp"

namespace hrc::vision {

/// Frame indices of a split into a training part and a calibration part.
struct TailSplit {
  std::vector<std::size_t> train;  ///< in frame order
  std::vector<std::size_t> calib;  ///< in frame order: each recording's tail is one contiguous segment
};

/// For every recording (a run of equal ids in recording_of_frame, in frame = video order) of n frames,
/// its last round(fraction * n) frames go to calib and the others to train. fraction in [0, 1], else
/// std::invalid_argument.
[[nodiscard]] TailSplit tail_split(const std::vector<std::string>& recording_of_frame, double fraction);

/// GraspSmoother(window, mean) (by default the mean of the logits of the last `window` frames) over
/// the rows, restarted wherever the segment id changes (the first row of every segment is its own
/// mean). segment_of_row must have one id per row, else std::invalid_argument. window 1 with the logit
/// mean returns the rows unchanged.
[[nodiscard]] std::vector<std::vector<float>> window_means(const std::vector<std::vector<float>>& logits,
                                                           const std::vector<std::string>& segment_of_row,
                                                           const GraspWindow& window,
                                                           GraspWindowMean mean = GraspWindowMean::logits);

}  // namespace hrc::vision
