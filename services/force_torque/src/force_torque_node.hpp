#pragma once
/// @file force_torque_node.hpp
/// hrc-force-torque: adapter between DDS and the contact-primitive pipeline of src/core/contact.
///
///   robot/wrench (WrenchStamped, sensor_stream) --> ContactClassifier --> perception/contact_primitive
///   supervisor/state (FsmState, state_latched) --> armed while state == contact.arm_state
///
/// The model is loaded in on_activate; a missing or incompatible model is a missing dependency: the
/// node logs the core's message (file, field, expected, found) and main() exits with code 3.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "contact/contact_classifier.hpp"
#include "contact/contact_model.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/perception.hpp"
#include "hrc_idl/system.hpp"

namespace hrc::force_torque {

/// Settings of the node (section `contact` of config/default.yaml).
struct NodeConfig {
  std::string model;                       ///< model directory; empty: $HRC_MODEL_DIR/contact, else models/contact
  bool always_armed{false};                ///< classify without waiting for the supervisor (tests, bring-up)
  std::string arm_state{"handover_ready"};  ///< supervisor FSM state in which contacts are classified
  int threads{1};                          ///< libtorch intra-op threads
  TriggerConfig trigger;                   ///< offset, thresholds, refractory period
};

/// Shared with main(): set when the service could not start because a dependency (the model) is unusable.
struct StartupStatus {
  bool dependency_unavailable{false};
};

/// Resolves an empty model setting to $HRC_MODEL_DIR/<name>, else models/<name>.
[[nodiscard]] std::filesystem::path resolve_model_dir(const std::string& configured, const std::string& name);

class ForceTorqueNode : public service::ServiceNode {
 public:
  explicit ForceTorqueNode(std::shared_ptr<StartupStatus> status)
      : ServiceNode("force_torque"), status_(std::move(status)) {}
  CallbackReturn on_configure(config::Reader& cfg) override;
  CallbackReturn on_activate() override;
  CallbackReturn on_deactivate() override;

 private:
  void on_wrench(const hrc_perception::msg::WrenchStamped& m);
  void on_state(const hrc_system::msg::FsmState& m);
  void set_armed(bool on, const std::string& why);
  void publish(const ContactPrimitive& p, const hrc_perception::msg::WrenchStamped& last);

  std::shared_ptr<StartupStatus> status_;
  NodeConfig cfg_;
  std::optional<ContactModel> model_;
  std::mutex mutex_;  ///< guards classifier_ and armed_ (callbacks run on vendor threads)
  std::optional<ContactClassifier> classifier_;
  bool armed_{false};
  std::uint64_t bad_samples_{0};
  std::optional<comm::Publisher<hrc_perception::msg::ContactPrimitive>> pub_;
  std::optional<comm::Subscriber<hrc_perception::msg::WrenchStamped>> wrench_sub_;
  std::optional<comm::Subscriber<hrc_system::msg::FsmState>> state_sub_;
};

}  // namespace hrc::force_torque
