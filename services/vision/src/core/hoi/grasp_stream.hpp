#pragma once
/// @file grasp_stream.hpp
/// Evaluation of the causal grasp window (GraspSmoother) beyond one recording: several window
/// lengths in one pass, and recordings played back to back without a reset (the service's view of a
/// hand that never leaves the camera), with the number of frames after an object switch until the
/// answer is the new object (switch latency).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hoi/grasp_classifier.hpp"

namespace hrc::vision {

/// Frames [begin, end) of one recording (consecutive frames with the same recording id).
struct Recording {
  std::size_t begin{0};
  std::size_t end{0};
};

/// Splits frames into runs of equal recording ids, in frame order.
[[nodiscard]] std::vector<Recording> split_recordings(const std::vector<std::string>& recording_of_frame);

/// Parses a comma-separated list of windows ("1,5,10,e0.1") given to `option`: each an integer in
/// 1..max_frames (a box of that many frames) or e<alpha> (exponential, parse_window), no duplicates.
/// Throws std::invalid_argument naming the option and the allowed values.
[[nodiscard]] std::vector<GraspWindow> parse_windows(const std::string& text, const std::string& option,
                                                     std::size_t max_frames = 100);

/// A permutation of 0..n-1 from a fixed seed (Fisher-Yates on std::mt19937_64, the same on every
/// standard library).
[[nodiscard]] std::vector<std::size_t> shuffled_order(std::size_t n, std::uint64_t seed);

/// Median of the values (mean of the two middle ones for an even count; 0 for none).
[[nodiscard]] double median(std::vector<double> values);

/// Counts of a stream (or of several streams pooled).
struct StreamStats {
  std::size_t frames{0};               ///< known-object frames played
  std::size_t argmax_correct{0};       ///< frames whose arg-max of the window mean is the true object
  std::size_t thresholded_correct{0};  ///< frames answered (thresholds) with the true object
  std::size_t switches{0};             ///< recordings whose object differs from the previous one's
  std::vector<double> argmax_latency;  ///< per switch answered in time: frames until the arg-max is the new object
  std::vector<double> thresholded_latency;  ///< the same for the thresholded answer
  std::size_t argmax_never{0};         ///< switches whose recording ended before the arg-max was the new object
  std::size_t thresholded_never{0};    ///< the same for the thresholded answer

  /// Adds the counts of another stream.
  void add(const StreamStats& other);
};

/// Plays the recordings `order` (indices into recs) back to back through one GraspSmoother(window)
/// over the logit rows, resetting it at every recording only if reset_each_recording. Every frame
/// of the played recordings must have label >= 0. A switch is a recording (not the first) whose
/// label differs from the previous recording's; its latency is the index, within the recording, of
/// the first frame whose answer is the new label (0 = right from the first frame). The thresholded
/// answer applies `thresholds` (hrc::ml::apply_thresholds) to the window mean; empty = arg-max only.
/// `mean` = what the window averages (GraspSmoother).
[[nodiscard]] StreamStats play_stream(const std::vector<std::vector<float>>& logits, const std::vector<int>& label,
                                      const std::vector<Recording>& recs, const std::vector<std::size_t>& order,
                                      const GraspWindow& window, const std::vector<float>& thresholds,
                                      bool reset_each_recording = false,
                                      GraspWindowMean mean = GraspWindowMean::logits);

}  // namespace hrc::vision
