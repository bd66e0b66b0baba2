#pragma once
/// @file contact_types.hpp
/// Vocabulary of the physical-interaction (contact primitive) classifier.

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrc::force_torque {

/// The four contact primitives of the LARCC cell.
enum class ContactType { Pull, Push, Shake, Twist };

/// Class names in label order (index = static_cast<size_t>(ContactType)).
inline const std::vector<std::string>& contact_class_names() {
  static const std::vector<std::string> names{"PULL", "PUSH", "SHAKE", "TWIST"};
  return names;
}

/// Result of classifying one triggered interaction.
struct ContactPrimitive {
  ContactType type{ContactType::Pull};
  double confidence{0.0};        ///< softmax output of the chosen class
  std::vector<float> probs;      ///< softmax output of every class
  double onset_time{0.0};        ///< time stamp of the first triggered sample (s)
};

/// Number of input channels: t, joint efforts j0..j5, wrist force fx fy fz, wrist torque mx my mz.
inline constexpr std::size_t kChannels = 13;
/// Sensor part of a sample (without t): j0..j5, fx, fy, fz, mx, my, mz.
using SensorSample = std::array<float, 12>;

/// A failure loading or using a model file: names the file, the field, expected and found values.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hrc::force_torque
