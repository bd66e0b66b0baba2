#pragma once
/// @file grasp_classifier.hpp
/// Grasped-object anticipation (Baptista et al. 2024, §4.2): 21 hand keypoints -> held object,
/// with per-object logit thresholds; below threshold the answer is "none / unsure".

#include <cstddef>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hoi/hand_preprocess.hpp"
#include "landmark_net.hpp"

namespace hrc::vision {

/// Classification of one hand.
struct GraspResult {
  std::optional<std::size_t> object;  ///< class index, nullopt = no object / unsure
  std::string name{"none"};           ///< class name or "none"
  double confidence{0.0};             ///< softmax of the arg-max class
  float logit{0.0f};                  ///< logit of the arg-max class
};

/// Model format tag of grasp models.
inline constexpr const char* kGraspModelFormat = "hrc-hoi-model";

/// What GraspSmoother averages over its window.
enum class GraspWindowMean {
  logits,  ///< the mean of the logit rows (the default)
  probs,   ///< log of the mean softmax of the rows (ensemble_logits over time); for models whose
           ///< logits are log-probabilities (ensembles) one frame passes through unchanged
};

/// Parses "logits" / "probs"; throws std::invalid_argument naming `option` and the allowed values.
[[nodiscard]] GraspWindowMean parse_window_mean(const std::string& text, const std::string& option);

/// The window of GraspSmoother: the last `frames` frames with equal weight (a box; the default), or,
/// with alpha in (0, 1], every past frame weighted by alpha (1 - alpha)^age (exponential, an
/// exponential moving average started at the first frame; `frames` is then unused). A box of N
/// frames and an exponential window with alpha = 2 / (N + 1) have the same mean age of their frames.
struct GraspWindow {
  std::size_t frames{1};
  double alpha{0.0};  ///< 0 = box

  GraspWindow(std::size_t n = 1) : frames(n == 0 ? 1 : n) {}  // NOLINT: implicit, a box of n frames
  /// Throws std::invalid_argument unless 0 < alpha <= 1.
  [[nodiscard]] static GraspWindow exponential(double alpha);
  [[nodiscard]] bool is_exponential() const { return alpha > 0.0; }
  /// "15" (box) or "e0.1" (exponential), the --vote / --calib-window spelling (parse_window).
  [[nodiscard]] std::string name() const;
  friend bool operator==(const GraspWindow& a, const GraspWindow& b) {
    return a.is_exponential() == b.is_exponential() && (a.is_exponential() ? a.alpha == b.alpha : a.frames == b.frames);
  }
};

/// Parses one window as spelt by GraspWindow::name(): an integer 1..max_frames (box) or "e" and a
/// number in (0, 1] (exponential). Throws std::invalid_argument naming `option` and the allowed values.
[[nodiscard]] GraspWindow parse_window(const std::string& text, const std::string& option, std::size_t max_frames = 100);

/// Causal temporal smoothing of one hand's classifications: the mean of the logit rows over the
/// window (for a box, the last `frames` frames, fewer at the start). The model's thresholds are
/// applied to that mean by GraspClassifier::decide, so a smoothed answer is accepted under the same
/// rule as a single frame. A 1-frame box passes every row through unchanged (logits mode).
class GraspSmoother {
 public:
  explicit GraspSmoother(GraspWindow window, GraspWindowMean mean = GraspWindowMean::logits);
  /// Adds one frame's logits and returns the mean over the window.
  [[nodiscard]] std::vector<float> push(const std::vector<float>& logits);
  void reset() {
    rows_.clear();
    ema_.clear();
  }
  [[nodiscard]] const GraspWindow& window() const { return window_; }
  [[nodiscard]] GraspWindowMean mean() const { return mean_; }

 private:
  [[nodiscard]] std::vector<float> push_exponential(const std::vector<float>& logits);
  GraspWindow window_;
  GraspWindowMean mean_;
  std::deque<std::vector<float>> rows_;  // box
  std::vector<double> ema_;              // exponential: running mean of the logits (or of the softmax)
};

/// The warning for a service that averages `window` frames (hoi.window) with a model whose thresholds
/// were calibrated on another window (meta.json thresholds_window); nullopt when they agree.
[[nodiscard]] std::optional<std::string> thresholds_window_mismatch(const LandmarkNetSpec& spec, const GraspWindow& window);

/// The window the model's thresholds were calibrated on (meta.json thresholds_window and
/// thresholds_window_alpha).
[[nodiscard]] GraspWindow thresholds_window(const LandmarkNetSpec& spec);

/// Wraps a trained LandmarkNet; the node calls classify() per frame.
class GraspClassifier {
 public:
  explicit GraspClassifier(LandmarkNet net) : net_(std::move(net)) {}
  /// Loads a model directory written by `hrc-hoi train`. Throws ModelError.
  [[nodiscard]] static GraspClassifier load(const std::filesystem::path& dir);

  /// Classifies preprocessed (normalised) landmarks.
  [[nodiscard]] GraspResult classify(const HandLandmarks& normalised) const;
  /// Selects the right hand of a raw frame, preprocesses and classifies it (nullopt: no hand).
  [[nodiscard]] std::optional<GraspResult> classify(const RawFrame& frame) const;
  /// Applies the model thresholds to a logit row.
  [[nodiscard]] GraspResult decide(const std::vector<float>& logits) const;

  [[nodiscard]] const LandmarkNet& net() const { return net_; }

 private:
  LandmarkNet net_;
};

/// One hand's stream of grasp answers, as the service makes them: the model's logits of each frame
/// (a normalising model updates its running input statistics with every frame, causally, as
/// `hrc-hoi eval` does), the GraspSmoother window over them, then the thresholds. reset() starts a
/// new window (a hand that was out of sight); the session statistics are kept, since they describe
/// the session, not the object held.
class GraspTracker {
 public:
  /// `classifier` must outlive the tracker.
  GraspTracker(const GraspClassifier& classifier, GraspWindow window, GraspWindowMean mean = GraspWindowMean::logits);
  [[nodiscard]] GraspResult push(const HandLandmarks& normalised);
  void reset() { smoother_.reset(); }
  /// The running input statistics (empty for a model without input normalisation).
  [[nodiscard]] const LandmarkNet::NormState& norm_state() const { return norm_; }

 private:
  const GraspClassifier* classifier_;
  GraspSmoother smoother_;
  LandmarkNet::NormState norm_;
};

}  // namespace hrc::vision
