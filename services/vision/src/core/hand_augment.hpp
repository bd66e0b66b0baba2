#pragma once
/// @file hand_augment.hpp
/// Training-time augmentation of 21 hand keypoints and derived (rotation-invariant) input features.
/// No libtorch here; LandmarkNet uses both.
///
/// Augmentation (augment_hand) acts on the preprocessed keypoints (image-like frame: x right, y down,
/// z = MediaPipe relative depth), before the model-input transform, in this order:
///  1. per-finger length scale: every bone of finger f (thumb 1-4, index 5-8, middle 9-12, ring 13-16,
///     pinky 17-20; the bone from the wrist or the finger's base included) is multiplied by
///     1 + U(-finger, finger), one factor per finger; the points of that finger move with their bones
///     (another hand size / proportions);
///  1b. joint bend: at each finger joint (the finger's base point and the next two), the points
///     after it rotate about it by U(-bend, bend) degrees about a random axis (another grasp of the
///     same object; bone lengths are kept);
///  2. random 3-D rotation about the centroid: axis uniform on the sphere, angle U(-rotate, rotate) deg
///     (a camera-pose change; a rigid motion, pairwise distances are kept);
///  3. depth scale: z about the hand's mean z multiplied by 1 + U(-depth, depth) (MediaPipe's relative
///     depth is estimated, its scale changes with the view); after the rotation, so that with a
///     rotation-invariant transform (palm) it stretches the hand along a random direction;
///  4. isotropic scale about the centroid 1 + U(-scale, scale);
///  5. Gaussian noise of SD `noise` on every coordinate.
/// Every term is off at 0.

#include <cstddef>
#include <random>
#include <string>
#include <vector>

#include "landmark_net.hpp"

namespace hrc::vision {

struct HandAugment {
  double finger{0.0};  ///< per-finger bone-length factor range (e.g. 0.1 = +-10 %)
  double depth{0.0};   ///< z scale range about the mean z
  double bend{0.0};    ///< max joint bend angle in degrees
  double rotate{0.0};  ///< max 3-D rotation angle in degrees
  double scale{0.0};   ///< isotropic scale range
  double noise{0.0};   ///< per-coordinate Gaussian SD
  [[nodiscard]] bool active() const { return finger > 0 || bend > 0 || depth > 0 || rotate > 0 || scale > 0 || noise > 0; }
};

/// One random augmentation of a hand (see the file comment).
[[nodiscard]] HandLandmarks augment_hand(const HandLandmarks& hand, const HandAugment& a, std::mt19937_64& rng);

/// Rotation of the points about their centroid by `deg` degrees about the unit axis (ax, ay, az).
[[nodiscard]] HandLandmarks rotate_hand(const HandLandmarks& hand, double ax, double ay, double az, double deg);

/// Input feature sets, named by '+'-joined parts (each computed from the transformed hand):
///  - "xyz": the 63 coordinates (always first; the only part the cnn's convolutions see);
///  - "dist": the 210 pairwise distances |p_i - p_j| (i < j), divided by the palm length |mid(5,17) - p0|
///    (invariant to rotation, translation and scale of the hand);
///  - "angles": 15 finger-joint cosines (between consecutive bones of each finger, wrist -> base bone
///    included) and 4 cosines between neighbouring finger base bones (5->6 vs 9->10 ...), 19 values.
[[nodiscard]] bool known_features(const std::string& features);
/// Number of values beyond the 63 coordinates ("xyz" -> 0, "xyz+dist" -> 210, "xyz+dist+angles" -> 229).
[[nodiscard]] std::size_t extra_feature_count(const std::string& features);
/// The values beyond the 63 coordinates, in the order of the name's parts.
[[nodiscard]] std::vector<float> extra_features(const HandLandmarks& hand, const std::string& features);

}  // namespace hrc::vision
