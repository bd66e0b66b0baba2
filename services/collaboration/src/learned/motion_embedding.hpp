#pragma once
/// @file motion_embedding.hpp
/// A learned cross-person motion representation for trigger detection (libtorch behind a pimpl:
/// this header does not include torch).
///
/// Beyond the paper: GhostAR projects the raw positions of the authored repetitions with PCA, so
/// a user who later repeats the gesture smaller, turned or in a drifted posture can leave the
/// threshold (the MSRC-12 misses, services/collaboration/docs/experiments.md). The embedding maps
/// the last `window` body-centred frames to a point in R^9, trained on persons other than the
/// ones evaluated so that the same phase of the same gesture lands on the same point whoever
/// performs it and however often: for two frames of one gesture the embedding distance is trained
/// towards the chord 2 sin(pi dphi) of their phase difference on the repetition cycle (phase =
/// linear time between consecutive action points), and frames of different gestures are pushed
/// at least `margin` apart (a contrastive loss, Hadsell et al. 2006). Amplitude, rotation about
/// the vertical and posture-offset augmentation adds the variations seen between repetitions.
/// Each gesture's cycle becomes a closed curve, so the detector's DTW (on the PCA of the
/// embedded authored repetitions, as before) compares phases rather than positions.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/feature_map.hpp"
#include "core/result.hpp"

namespace hrc::collaboration {

/// One training recording: a body-centred clip (hands relative to the head), its action points
/// (s, clip clock) and its gesture and person.
struct EmbeddingSequence {
  const MotionClip* clip{nullptr};
  std::vector<double> action_points;
  int gesture{0};
  std::string person;
};

struct EmbeddingConfig {
  int window{20};        ///< frames seen per output, [4, 90]
  int hidden{128};       ///< width of the two hidden layers, [8, 1024]
  int epochs{30};        ///< [1, 1000]
  int batches{200};      ///< batches per epoch, [1, 100000]
  int batch{256};        ///< pairs per batch, [8, 8192]
  double lr{1e-3};       ///< Adam learning rate, (0, 1]
  double margin{2.0};    ///< different gestures at least this far apart, (0, 10]
  double same_sequence{0.4};   ///< share of partners from the anchor's own sequence, [0, 1]
  double other_gesture{0.3};   ///< share of partners from another gesture, [0, 1]
  double near_phase{0.5};      ///< share of same-gesture partners within +-0.1 of the anchor's phase, [0, 1]
  double max_interval_s{4.0};  ///< consecutive action points further apart are a pause: not labelled
  double aug_scale{0.2};       ///< amplitude factor in [1 - s, 1 + s], [0, 0.9]
  double aug_rotate_deg{20.0}; ///< rotation about the vertical (Kinect y) in [-r, r], [0, 180]
  double aug_offset_m{0.03};   ///< per-hand posture offset per axis in [-o, o] m, [0, 1]
  std::uint64_t seed{1};
  int threads{2};
};

Status validate(const EmbeddingConfig& cfg);

/// Few-shot adaptation of a trained embedding to one user (MotionEmbedding::adapted).
struct EmbeddingAdaptConfig {
  int batches{100};        ///< batches of further training, [1, 100000]
  double lr{3e-4};         ///< Adam learning rate, (0, 1]
  double user_share{0.5};  ///< share of anchors from the user's sequence (the rest replay), [0, 1]
  std::uint64_t seed{1};
};

Status validate(const EmbeddingAdaptConfig& cfg);

/// The mean loss of each epoch, and how much labelled data training saw.
struct EmbeddingTrainLog {
  std::vector<double> epoch_loss;
  std::size_t labelled_frames{0}, sequences{0}, gestures{0};
};

class MotionEmbedding : public FeatureMap {
 public:
  /// Trains on the sequences (at least 2 gestures, each with a sequence of >= 2 action points
  /// closer than max_interval_s). progress(epoch, epochs, loss) is called after each epoch.
  static Result<std::shared_ptr<MotionEmbedding>> train(
      const std::vector<EmbeddingSequence>& data, const EmbeddingConfig& cfg,
      const std::function<void(int, int, double)>& progress = {});
  ~MotionEmbedding() override;
  MotionEmbedding(const MotionEmbedding&) = delete;
  MotionEmbedding& operator=(const MotionEmbedding&) = delete;

  /// Frame i embeds frames max(0, i - window + 1) .. i (the first frame repeated before the start).
  MotionClip apply(const MotionClip& clip) const override;
  /// Mean loss over `batches` batches of pairs drawn from data (no augmentation; e.g. persons the
  /// embedding was not trained on), the training objective's measure of how well it generalises.
  Result<double> loss(const std::vector<EmbeddingSequence>& data, int batches = 50, std::uint64_t seed = 1) const;
  /// A copy trained further on the user's authored repetitions (its labelled cycles; the same
  /// loss and augmentation), the replay data keeping the other gestures apart: anchors come from
  /// the user with probability user_share and otherwise from the replay data, partners by the
  /// training shares (the user's own sequence for "same sequence"). The normalisation stays this
  /// one's. An error if the user has no labelled cycle (consecutive action points at most
  /// max_interval_s apart) or the replay data fewer than 2 gestures.
  Result<std::shared_ptr<MotionEmbedding>> adapted(const EmbeddingSequence& user,
                                                   const std::vector<EmbeddingSequence>& replay,
                                                   const EmbeddingAdaptConfig& cfg) const;
  const EmbeddingConfig& config() const;
  const EmbeddingTrainLog& log() const;

 private:
  struct Impl;
  explicit MotionEmbedding(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrc::collaboration
