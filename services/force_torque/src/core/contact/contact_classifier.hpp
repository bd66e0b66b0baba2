#pragma once
/// @file contact_classifier.hpp
/// Online contact-primitive pipeline (Baptista et al. 2024, §3.2): acquire the static offset of
/// gripper and object, wait for a force (or torque) that is strong and sustained enough, collect
/// the window and classify it.

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "contact/contact_types.hpp"

namespace hrc::force_torque {

class ContactModel;

/// Trigger and window parameters; samples are expected at rate_hz.
struct TriggerConfig {
  double rate_hz{100.0};             ///< input sample rate
  std::size_t offset_samples{50};    ///< samples averaged for the static offset after arming
  double force_threshold{6.0};       ///< |F - F0| (N) that counts as interaction
  double torque_threshold{0.8};      ///< |M - M0| (N m) that counts as interaction
  std::size_t sustain_samples{5};    ///< consecutive samples above threshold to trigger
  std::size_t refractory_samples{50};///< minimum samples after a classification before re-arming
  double release_ratio{0.5};         ///< re-arm once below release_ratio x threshold
  double drift_alpha{0.002};         ///< offset tracking rate while idle (0 = fixed offset)
};

/// Window classifier: maps a (window x kChannels) row-major window to class probabilities.
using WindowClassifier = std::function<std::vector<float>(const std::vector<float>&)>;

/// Online pipeline; a node calls push() for every wrench + joint-effort sample.
class ContactClassifier {
 public:
  enum class State { Disarmed, AcquiringOffset, Idle, Collecting, Refractory };

  ContactClassifier(TriggerConfig cfg, std::size_t window, WindowClassifier classify);
  /// Uses a loaded model (kept by reference: it must outlive the classifier).
  ContactClassifier(TriggerConfig cfg, const ContactModel& model);

  /// Arms (restarts offset acquisition) or disarms the classifier.
  void armed(bool on);
  /// Feeds one sample (time in s); returns a primitive when a triggered window is complete.
  [[nodiscard]] std::optional<ContactPrimitive> push(double t, const SensorSample& sample);

  [[nodiscard]] State state() const { return state_; }
  [[nodiscard]] const SensorSample& offset() const { return offset_; }

 private:
  [[nodiscard]] bool above(const SensorSample& d, double ratio) const;
  [[nodiscard]] SensorSample relative(const SensorSample& s) const;
  [[nodiscard]] ContactPrimitive classify_window();

  TriggerConfig cfg_;
  std::size_t window_;
  WindowClassifier classify_;
  State state_{State::Disarmed};
  SensorSample offset_{};
  std::vector<double> offset_sum_;
  std::size_t count_{0};
  std::vector<std::pair<double, SensorSample>> pending_;
};

}  // namespace hrc::force_torque
