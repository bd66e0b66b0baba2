#pragma once
/// @file landmark_net.hpp
/// Classifier over 21 hand landmarks (x, y, z), shared by grasped-object anticipation and hand
/// gestures. libtorch stays behind a pimpl: this header does not include torch.
///
/// Architectures: "mlp" (63 -> 256 -> 128 -> K, ReLU, dropout 0.3) and "cnn" (1-D convolutions
/// along the 21 keypoints with 3 input channels, then two dense layers), in the spirit of the
/// CNN of Amaral et al., "Hand grasping patterns for object recognition" (upstream repository
/// lardemua/object-grasping-pattern-recognition); the exact upstream layers are not reproduced.
///
/// A model is a directory: meta.json (format tag, architecture, input shape, classes, per-class
/// logit thresholds, extra tool metadata) and weights.pt (torch::save of the parameters).
///
/// Input features (meta.json input.features, hand_augment.hpp): "xyz" (default) or "xyz+dist",
/// "xyz+angles", "xyz+dist+angles": rotation-invariant values computed from the transformed hand and
/// concatenated after the convolutions (cnn) or to the 63 coordinates (mlp).
///
/// Session input normalisation (input_norm.hpp; meta.json input_norm, absent = off): the 63 transformed
/// coordinates of each member are normalised by running statistics of the session the model runs in
/// (NormState, one InputNorm per member, starting at that member's training statistics weighted as
/// input_norm.prior_weight frames); in training each session's frames by that session's own statistics
/// (computed on its un-augmented transformed frames, applied to the augmented ones). Only with "xyz" features.
///
/// Ensembles: a model of K > 1 networks (trained with seeds seed, seed+1, ...; members may differ in
/// arch, transform and features) lists them in meta.json "members" ({file: member_<i>.pt, arch,
/// transform, features}; each file like weights.pt; the top-level fields = member 0's); its
/// logits are log(mean over members of softmax(member logits)), so softmax(logits) is the members'
/// mean probability and the per-class thresholds apply to that mean (calibrated on it). K = 1 stores
/// weights.pt and returns the network's own logits, as before. Format version 1 = one network with
/// "xyz" features (readable by older builds), 2 = anything else.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "input_norm.hpp"

namespace hrc::vision {

/// 21 hand keypoints in MediaPipe order, (x, y, z) each.
using HandLandmarks = std::array<std::array<float, 3>, 21>;

/// A failure loading or using a model: names the file, the field, expected and found values.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest meta.json thresholds_window accepted on load (the service's hoi.window range).
inline constexpr std::size_t kMaxThresholdsWindow = 100;

/// Network description stored in meta.json.
struct LandmarkNetSpec {
  std::string format{"hrc-landmark-model"};  ///< tag checked on load (e.g. "hrc-hoi-model")
  std::string arch{"cnn"};                   ///< "mlp" or "cnn"
  std::vector<std::string> classes;
  std::vector<float> thresholds;             ///< per-class logit thresholds (empty = none)
  /// The decision the thresholds were calibrated on: the mean logits of this many frames (GraspSmoother);
  /// meta.json thresholds_window, 1..kMaxThresholdsWindow (absent = 1, single frames, older models).
  std::size_t thresholds_window{1};
  /// meta.json thresholds_window_alpha, (0, 1]: the thresholds were calibrated on an exponential
  /// window (GraspWindow) instead of a box of thresholds_window frames; absent = 0 (box).
  double thresholds_window_alpha{0.0};
  /// Input transform applied to every sample before the network (hand_frame.hpp: "none", "palm",
  /// "palm2d"); stored as meta.json input.transform (absent = "none").
  std::string transform{"none"};
  /// Input features (see above), meta.json input.features (absent = "xyz").
  std::string features{"xyz"};
  /// Session input normalisation (see above) and the weight of the training statistics, in frames.
  InputNormMode input_norm{InputNormMode::off};
  double norm_prior{500.0};
  nlohmann::json extra = nlohmann::json::object();  ///< tool-specific metadata
};

/// Training hyper-parameters.
struct LandmarkTrainConfig {
  int epochs{40};
  std::size_t batch{64};
  double lr{1e-3};
  double weight_decay{1e-4};
  std::uint64_t seed{1};
  double noise{0.01};        ///< Gaussian jitter on coordinates during training (0 = off)
  double rotate_deg{10.0};   ///< random in-plane rotation about the centre (0 = off; not used with a
                             ///< transform, which is rotation-invariant: jitter is then added before it)
  // Augmentation before the transform (hand_augment.hpp; all off by default). With any of these, or
  // with a transform or extra features, `noise` is the per-coordinate jitter of augment_hand and
  // rotate_deg is not used.
  double finger{0.0};         ///< per-finger bone-length range
  double bend{0.0};           ///< max joint bend, degrees
  double depth{0.0};          ///< z-scale range
  double rotate3d_deg{0.0};   ///< random 3-D rotation, max angle
  double scale{0.0};          ///< isotropic scale range
  double label_smoothing{0.0};
  int ensemble{1};            ///< number of networks (seeds seed, seed+1, ...)
  int threads{2};
  bool verbose{false};
};

/// A trained landmark classifier (logits out).
class LandmarkNet {
 public:
  LandmarkNet(LandmarkNet&&) noexcept;
  LandmarkNet& operator=(LandmarkNet&&) noexcept;
  ~LandmarkNet();

  [[nodiscard]] static LandmarkNet create(const LandmarkNetSpec& spec, std::uint64_t seed = 1);
  /// session: the session of every frame (needed when spec.input_norm is not off: each session's
  /// frames are normalised by that session's statistics).
  [[nodiscard]] static LandmarkNet train(const LandmarkNetSpec& spec, const std::vector<HandLandmarks>& x,
                                         const std::vector<std::size_t>& y, const LandmarkTrainConfig& cfg,
                                         const std::vector<int>& session = {});
  /// Loads dir; expected_format must match meta.json "format". Throws ModelError.
  [[nodiscard]] static LandmarkNet load(const std::filesystem::path& dir, const std::string& expected_format);
  void save(const std::filesystem::path& dir) const;

  /// Combines trained models with the same format and classes into one ensemble (the members of all,
  /// in order, each keeping its own arch, transform and features; thresholds and extra of the first,
  /// spec().arch/transform/features = the first member's). Throws ModelError naming the difference.
  [[nodiscard]] static LandmarkNet combine(std::vector<LandmarkNet> parts);

  /// Raw logits (inputs of the softmax), one row per sample; for an ensemble log of the mean softmax.
  /// A normalising model uses its training statistics here (norm_state(), not updated).
  [[nodiscard]] std::vector<std::vector<float>> logits(const std::vector<HandLandmarks>& x) const;

  /// Running input statistics of a normalising model: one InputNorm per member (empty when off).
  using NormState = std::vector<InputNorm>;
  /// The state at the start of a session: each member's training statistics weighted as
  /// prior_weight frames (default: the model's input_norm.prior_weight).
  [[nodiscard]] NormState norm_state(std::optional<double> prior_weight = std::nullopt) const;
  /// The statistics of exactly these frames (no prior): the whole-session statistics.
  [[nodiscard]] NormState session_state(const std::vector<HandLandmarks>& x) const;
  /// Logits of frames in arrival order: with update, every frame first adds its input to `state`
  /// (causal: the statistics include the frames up to and including it), then is normalised by it.
  [[nodiscard]] std::vector<std::vector<float>> logits(const std::vector<HandLandmarks>& x, NormState& state,
                                                       bool update = true) const;
  [[nodiscard]] bool normalises() const { return spec().input_norm != InputNormMode::off; }

  [[nodiscard]] const LandmarkNetSpec& spec() const;
  [[nodiscard]] LandmarkNetSpec& spec();
  [[nodiscard]] std::size_t parameter_count() const;
  [[nodiscard]] std::size_t members() const;
  /// "arch/transform/features" of member i (e.g. "cnn/palm/xyz").
  [[nodiscard]] std::string member_pipeline(std::size_t i) const;
  [[nodiscard]] std::vector<std::int64_t> output_shape(std::int64_t n) const;

 private:
  struct Impl;
  explicit LandmarkNet(std::unique_ptr<Impl> impl);
  [[nodiscard]] std::vector<std::vector<float>> logits_impl(const std::vector<HandLandmarks>& x, NormState* state,
                                                            bool update) const;
  std::unique_ptr<Impl> impl_;
};

/// Sets libtorch's intra-op thread count (1 in tests).
void set_torch_threads(int n);

/// log(mean_k softmax(rows[k])): the ensemble logits of one sample from its members' logits.
[[nodiscard]] std::vector<float> ensemble_logits(const std::vector<std::vector<float>>& member_logits);

/// Softmax of one logit row.
[[nodiscard]] std::vector<float> softmax(const std::vector<float>& logits);

}  // namespace hrc::vision
