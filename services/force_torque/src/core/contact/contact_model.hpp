#pragma once
/// @file contact_model.hpp
/// Contact-primitive network (libtorch behind a pimpl: this header does not include torch).
///
/// Architectures:
///  - "paper": the MLP of Baptista et al. 2024 (Robotics 13(7):107, doi:10.3390/robotics13070107, §3.2):
///    13 channels x 20 samples -> 64 ReLU -> 32 SELU -> 32 SELU -> 20 % dropout -> 4 softmax.
///  - "cnn": a small 1-D CNN over time (3 conv blocks with batch norm, global average pooling).
///
/// A model is saved as a directory: meta.json (format, version, architecture, input shape,
/// normalisation, class names, ensemble size) and weights.pt. A single network is stored as
/// torch::save of its module (format version 1 and 2); an ensemble of K networks (version 2,
/// "members": K) stores every member in the same weights.pt, under the archive keys member_0 ..
/// member_{K-1}. An ensemble shares one input pipeline and predicts the mean of the members'
/// softmax outputs, so a node loads and uses it exactly like a single network.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_types.hpp"
#include "contact/dataset.hpp"

namespace hrc::force_torque {

/// Everything needed to rebuild a model and its input pipeline.
struct ModelSpec {
  std::string arch{"paper"};                       ///< "paper" or "cnn"
  std::size_t channels{kChannels};                 ///< input channels
  std::size_t window{20};                          ///< input samples (100 Hz)
  std::string norm{"zscore"};                      ///< "zscore", "minmax" or "none"
  /// "none", or "first": subtract the window's first sample from every sample, per channel, before
  /// normalisation. Makes the input independent of the static offset, so raw recorded windows and
  /// the online (offset-removed) windows give identical inputs.
  std::string baseline{"none"};
  std::vector<float> offset;                       ///< per channel: mean (zscore) or min (minmax)
  std::vector<float> scale;                        ///< per channel: std (zscore) or max-min (minmax)
  std::vector<std::string> classes{contact_class_names()};
};

/// Training hyper-parameters.
struct TrainConfig {
  int epochs{60};
  std::size_t batch{64};
  double lr{1e-3};
  double weight_decay{1e-4};
  std::uint64_t seed{1};
  bool augment{false};     ///< random gain, noise and start shift (<= 5 samples)
  int threads{2};          ///< torch intra-op threads
  int ensemble{1};         ///< number of networks, trained with seeds seed, seed+1, ...
  bool verbose{false};
};

/// A trained contact classifier.
class ContactModel {
 public:
  ContactModel(ContactModel&&) noexcept;
  ContactModel& operator=(ContactModel&&) noexcept;
  ~ContactModel();

  /// Trains a new model (cfg.ensemble networks); spec.offset/scale are computed from the training windows.
  [[nodiscard]] static ContactModel train(ModelSpec spec, const std::vector<LabelledWindow>& data,
                                          const TrainConfig& cfg);
  /// An untrained model with the given spec (normalisation must be set if norm != "none").
  [[nodiscard]] static ContactModel create(const ModelSpec& spec, std::uint64_t seed = 1);
  /// Loads a model directory; throws ModelError naming file, field, expected and found values.
  [[nodiscard]] static ContactModel load(const std::filesystem::path& dir);
  /// Joins models with the same spec (architecture, window, normalisation and its values, classes)
  /// into one ensemble; throws ModelError naming the first difference.
  [[nodiscard]] static ContactModel combine(std::vector<ContactModel> models);
  /// Saves meta.json and weights.pt into dir (created if needed).
  void save(const std::filesystem::path& dir) const;

  /// Softmax outputs (the mean over the members for an ensemble) for windows of at least spec().window steps (steps x channels row-major;
  /// the first spec().window steps are used).
  [[nodiscard]] std::vector<std::vector<float>> predict(const std::vector<std::vector<float>>& windows) const;
  /// Same as predict, for labelled windows.
  [[nodiscard]] std::vector<std::vector<float>> predict(const std::vector<LabelledWindow>& windows) const;

  [[nodiscard]] const ModelSpec& spec() const;
  /// Number of networks averaged by predict() (1 = a single network).
  [[nodiscard]] std::size_t members() const;
  /// Number of trainable parameters (all members).
  [[nodiscard]] std::size_t parameter_count() const;
  /// Output shape for a batch of n windows, as a check of the network wiring.
  [[nodiscard]] std::vector<std::int64_t> output_shape(std::int64_t n) const;

 private:
  struct Impl;
  explicit ContactModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Sets libtorch's intra-op thread count (call before training in tests: 1).
void set_torch_threads(int n);

}  // namespace hrc::force_torque
