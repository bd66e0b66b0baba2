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

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hrc::vision {

/// 21 hand keypoints in MediaPipe order, (x, y, z) each.
using HandLandmarks = std::array<std::array<float, 3>, 21>;

/// A failure loading or using a model: names the file, the field, expected and found values.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Network description stored in meta.json.
struct LandmarkNetSpec {
  std::string format{"hrc-landmark-model"};  ///< tag checked on load (e.g. "hrc-hoi-model")
  std::string arch{"cnn"};                   ///< "mlp" or "cnn"
  std::vector<std::string> classes;
  std::vector<float> thresholds;             ///< per-class logit thresholds (empty = none)
  /// Input transform applied to every sample before the network (hand_frame.hpp: "none", "palm",
  /// "palm2d"); stored as meta.json input.transform (absent = "none").
  std::string transform{"none"};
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
  [[nodiscard]] static LandmarkNet train(const LandmarkNetSpec& spec, const std::vector<HandLandmarks>& x,
                                         const std::vector<std::size_t>& y, const LandmarkTrainConfig& cfg);
  /// Loads dir; expected_format must match meta.json "format". Throws ModelError.
  [[nodiscard]] static LandmarkNet load(const std::filesystem::path& dir, const std::string& expected_format);
  void save(const std::filesystem::path& dir) const;

  /// Raw logits (inputs of the softmax), one row per sample.
  [[nodiscard]] std::vector<std::vector<float>> logits(const std::vector<HandLandmarks>& x) const;

  [[nodiscard]] const LandmarkNetSpec& spec() const;
  [[nodiscard]] LandmarkNetSpec& spec();
  [[nodiscard]] std::size_t parameter_count() const;
  [[nodiscard]] std::vector<std::int64_t> output_shape(std::int64_t n) const;

 private:
  struct Impl;
  explicit LandmarkNet(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Sets libtorch's intra-op thread count (1 in tests).
void set_torch_threads(int n);

/// Softmax of one logit row.
[[nodiscard]] std::vector<float> softmax(const std::vector<float>& logits);

}  // namespace hrc::vision
