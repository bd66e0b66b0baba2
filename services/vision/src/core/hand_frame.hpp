#pragma once
/// @file hand_frame.hpp
/// Model-input transforms of 21 hand keypoints, applied after the upstream preprocessing
/// (normalise_hand) and identically in training, evaluation and the service (LandmarkNet applies
/// the transform named in its meta.json).
///
///  - "none": the keypoints as given.
///  - "palm": coordinates in a palm frame. Origin = wrist (0); e1 = unit vector from the wrist to
///    the midpoint of the index MCP (5) and pinky MCP (17); e2 = pinky MCP -> index MCP made
///    orthogonal to e1; e3 = e1 x e2 (palm normal); lengths divided by the palm length
///    |mid(5,17) - wrist|. Invariant to translation, uniform scale and any 3-D rotation of the hand,
///    so it removes how the hand is held relative to the camera and keeps its shape (the grasp).
///  - "palm2d": in-plane only. Origin = wrist, rotation about the camera axis so that the projected
///    wrist -> mid(5,17) direction becomes +y, lengths divided by the projected palm length; z is
///    kept (scaled the same way). Invariant to translation, uniform scale and in-image rotation.
/// A mirrored (left) hand maps to the right hand with e3 negated in "palm" (see mirror_x).

#include <string>

#include "landmark_net.hpp"

namespace hrc::vision {

/// Applies a named transform; throws ModelError for an unknown name.
[[nodiscard]] HandLandmarks transform_hand(const HandLandmarks& hand, const std::string& transform);

/// True for "none", "palm" and "palm2d".
[[nodiscard]] bool known_hand_transform(const std::string& transform);

/// The palm-frame coordinates described above (a degenerate hand, e.g. all points equal, gives the
/// wrist-centred points unscaled).
[[nodiscard]] HandLandmarks palm_frame(const HandLandmarks& hand);

/// The in-plane palm alignment described above.
[[nodiscard]] HandLandmarks palm_frame_2d(const HandLandmarks& hand);

/// Mirror image x -> 1 - x (normalised image coordinates): a left hand seen as a right hand.
[[nodiscard]] HandLandmarks mirror_x(const HandLandmarks& hand);

}  // namespace hrc::vision
