#pragma once
/// @file gesture_synth.hpp
/// Documented generator of labelled hand-landmark sequences for the gestures A, F, L, Y (ASL)
/// and NONE. There is no public landmark data set for the LARCC gestures, so this stands in for it.
///
/// Model: a kinematic hand in MediaPipe order (wrist, 4 thumb points, 4 points per finger). Each
/// finger has an abduction angle and three flexion angles (MCP, PIP, DIP; thumb: CMC, MCP, IP).
///  - A: four fingers curled into a fist, thumb extended along the side of the index.
///  - F: index flexed so that its tip meets the thumb tip (circle), middle/ring/pinky extended.
///  - L: index extended, thumb abducted ~90 degrees, other fingers curled.
///  - Y: thumb and pinky extended and spread, other fingers curled.
///  - NONE: random joint angles (uniform over the range of motion) plus common non-gestures
///    (open palm, pointing, relaxed half-curl); random poses closer than a margin to one of the
///    four prototypes are kept, so NONE contains hard negatives.
/// Variation: each Person has segment-length scales (+-12 %), palm width, per-joint angle offsets
/// (sigma 8 degrees) and a preferred orientation; each frame adds angle jitter (sigma 4 degrees),
/// a random 3-D rotation (in-plane +-25, out of plane +-30 degrees) and landmark noise (sigma 1.5 %
/// of hand size, like MediaPipe jitter). Sequences hold a gesture for a random duration and
/// interpolate joint angles over a few frames between gestures (transition frames are labelled NONE).
/// Frames are returned already normalised with normalise_hand().

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "landmark_net.hpp"

namespace hrc::vision {

/// Gesture classes; None is the last index (4).
enum class Gesture { A, F, L, Y, None };
inline constexpr std::size_t kGestureClasses = 5;
inline const std::vector<std::string>& gesture_class_names() {
  static const std::vector<std::string> n{"A", "F", "L", "Y", "NONE"};
  return n;
}

/// Joint angles of a hand (radians): per finger (thumb, index, middle, ring, pinky)
/// {abduction, flex1, flex2, flex3}.
using HandPose = std::array<std::array<float, 4>, 5>;

/// Person-specific parameters.
struct Person {
  std::array<float, 5> length_scale{1, 1, 1, 1, 1};
  float palm_width{1.0f};
  HandPose offset{};
  float roll{0}, pitch{0}, yaw{0};
};

/// A labelled sequence (one label per frame, 4 = NONE).
struct GestureSequence {
  std::vector<HandLandmarks> frames;
  std::vector<std::size_t> label;
  std::vector<bool> transition;  ///< frame is part of a transition between gestures
};

/// Seeded generator.
class GestureSynth {
 public:
  explicit GestureSynth(std::uint64_t seed) : rng_(seed) {}
  [[nodiscard]] Person random_person();
  /// Prototype joint angles of a gesture (None: a random non-gesture pose).
  [[nodiscard]] HandPose pose_of(Gesture g);
  /// Landmarks (normalised) of a pose for a person, with per-frame variation.
  [[nodiscard]] HandLandmarks render(const HandPose& pose, const Person& p);
  /// Independent frames: n per class in classes.
  [[nodiscard]] GestureSequence frames(const std::vector<Gesture>& classes, std::size_t n_per_class, std::size_t people);
  /// Continuous sequence for one person: `segments` holds of random gestures (NONE included with
  /// probability none_prob), each hold_min..hold_max frames, separated by transition frames.
  [[nodiscard]] GestureSequence sequence(const Person& p, std::size_t segments, std::size_t hold_min,
                                         std::size_t hold_max, std::size_t transition, double none_prob);

 private:
  float uni(float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng_); }
  float gauss(float s) { return std::normal_distribution<float>(0.f, s)(rng_); }
  std::mt19937_64 rng_;
};

}  // namespace hrc::vision
