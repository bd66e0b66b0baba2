#include "force_torque_node.hpp"

#include <cmath>
#include <cstdlib>

#include "hrc/comm/qos_profiles.hpp"

namespace hrc::force_torque {
namespace {

using hrc_perception::msg::ContactPrimitiveKind;

double seconds(const hrc_common::msg::Time& t) { return t.sec + 1e-9 * t.nanosec; }

hrc_common::msg::Time to_time(double s) {
  hrc_common::msg::Time t;
  t.sec = static_cast<std::int32_t>(std::floor(s));
  t.nanosec = static_cast<std::uint32_t>(std::llround((s - std::floor(s)) * 1e9) % 1'000'000'000);
  return t;
}

ContactPrimitiveKind to_kind(ContactType t) {
  switch (t) {
    case ContactType::Pull: return ContactPrimitiveKind::CONTACT_PULL;
    case ContactType::Push: return ContactPrimitiveKind::CONTACT_PUSH;
    case ContactType::Shake: return ContactPrimitiveKind::CONTACT_SHAKE;
    case ContactType::Twist: return ContactPrimitiveKind::CONTACT_TWIST;
  }
  return ContactPrimitiveKind::CONTACT_NONE;
}

}  // namespace

std::filesystem::path resolve_model_dir(const std::string& configured, const std::string& name) {
  if (!configured.empty()) return configured;
  if (const char* d = std::getenv("HRC_MODEL_DIR"); d && *d) return std::filesystem::path(d) / name;
  return std::filesystem::path("models") / name;
}

service::CallbackReturn ForceTorqueNode::on_configure(config::Reader& cfg) {
  cfg.read("contact.model", cfg_.model);
  cfg.read("contact.always_armed", cfg_.always_armed);
  cfg.read("contact.arm_state", cfg_.arm_state);
  cfg.read("contact.threads", cfg_.threads, 1, 16);
  auto& t = cfg_.trigger;
  cfg.read("contact.trigger.rate_hz", t.rate_hz, 10.0, 2000.0);
  cfg.read("contact.trigger.offset_samples", t.offset_samples, std::size_t{1}, std::size_t{10000});
  cfg.read("contact.trigger.force_threshold", t.force_threshold, 0.1, 200.0);
  cfg.read("contact.trigger.torque_threshold", t.torque_threshold, 0.01, 50.0);
  cfg.read("contact.trigger.sustain_samples", t.sustain_samples, std::size_t{1}, std::size_t{1000});
  cfg.read("contact.trigger.refractory_samples", t.refractory_samples, std::size_t{0}, std::size_t{100000});
  cfg.read("contact.trigger.release_ratio", t.release_ratio, 0.01, 1.0);
  cfg.read("contact.trigger.drift_alpha", t.drift_alpha, 0.0, 0.5);
  if (cfg_.arm_state.empty() && !cfg_.always_armed) cfg.fail("contact.arm_state", "is empty (the node would never arm)");
  return CallbackReturn::Success;
}

service::CallbackReturn ForceTorqueNode::on_activate() {
  const auto dir = resolve_model_dir(cfg_.model, "contact");
  try {
    set_torch_threads(cfg_.threads);
    model_.emplace(ContactModel::load(dir));
  } catch (const std::exception& e) {
    report_error("contact model unavailable at '" + dir.string() + "' (set contact.model or $HRC_MODEL_DIR): " + e.what());
    status_->dependency_unavailable = true;
    return CallbackReturn::Failure;
  }
  HRC_LOG_INFO(log(), "loaded contact model {} ({} x {} samples, {} networks, {} parameters)", dir.string(),
               model_->spec().arch, model_->spec().window, model_->members(), model_->parameter_count());
  classifier_.emplace(cfg_.trigger, *model_);

  auto pub = participant().create_publisher<hrc_perception::msg::ContactPrimitive>("perception/contact_primitive",
                                                                                   comm::qos::event());
  if (!pub) {
    report_error(pub.error().message);
    return CallbackReturn::Error;
  }
  pub_.emplace(std::move(pub).value());
  if (cfg_.always_armed) set_armed(true, "contact.always_armed");
  auto st = participant().create_subscriber<hrc_system::msg::FsmState>(
      "supervisor/state", comm::qos::state_latched(),
      [this](const hrc_system::msg::FsmState& m, const comm::SampleInfo&) { on_state(m); });
  if (!st) {
    report_error(st.error().message);
    return CallbackReturn::Error;
  }
  state_sub_.emplace(std::move(st).value());
  auto ws = participant().create_subscriber<hrc_perception::msg::WrenchStamped>(
      "robot/wrench", comm::qos::sensor_stream(),
      [this](const hrc_perception::msg::WrenchStamped& m, const comm::SampleInfo&) { on_wrench(m); });
  if (!ws) {
    report_error(ws.error().message);
    return CallbackReturn::Error;
  }
  wrench_sub_.emplace(std::move(ws).value());
  require("a writer on robot/wrench", [this] { return wrench_sub_->matched_count() > 0; });
  return CallbackReturn::Success;
}

service::CallbackReturn ForceTorqueNode::on_deactivate() {
  wrench_sub_.reset();
  state_sub_.reset();
  return CallbackReturn::Success;
}

void ForceTorqueNode::set_armed(bool on, const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (on == armed_) return;
  armed_ = on;
  classifier_->armed(on);  // arming restarts the static-offset acquisition
  HRC_LOG_INFO(log(), "{} ({})", on ? "armed" : "disarmed", why);
}

void ForceTorqueNode::on_state(const hrc_system::msg::FsmState& m) {
  if (cfg_.always_armed) return;
  set_armed(m.state == cfg_.arm_state, "supervisor state '" + m.state + "'");
}

void ForceTorqueNode::on_wrench(const hrc_perception::msg::WrenchStamped& m) {
  count_in();
  if (m.efforts.size() < 6) {
    count_dropped();
    if (bad_samples_++ % 1000 == 0) {
      HRC_LOG_WARN(log(), "robot/wrench sample with {} joint efforts (6 needed) dropped ({} so far)", m.efforts.size(),
                   bad_samples_);
    }
    return;
  }
  SensorSample s{};
  for (std::size_t i = 0; i < 6; ++i) s[i] = static_cast<float>(m.efforts[i]);
  const auto& w = m.wrench;
  const double v[6] = {w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z};
  for (std::size_t i = 0; i < 6; ++i) s[6 + i] = static_cast<float>(v[i]);
  std::optional<ContactPrimitive> p;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      p = classifier_->push(seconds(m.header.stamp), s);
    } catch (const std::exception& e) {
      count_dropped();
      report_error(std::string("classification failed: ") + e.what());
    }
    if (p) publish(*p, m);
  }
}

void ForceTorqueNode::publish(const ContactPrimitive& p, const hrc_perception::msg::WrenchStamped& last) {
  hrc_perception::msg::ContactPrimitive out;
  out.header.stamp = to_time(p.onset_time);
  out.header.frame_id = last.header.frame_id;
  out.header.source = name().substr(0, 64);
  out.robot_id = last.robot_id;
  out.kind = to_kind(p.type);
  out.confidence = static_cast<float>(p.confidence);
  // Direction and magnitude of the force at the end of the window, relative to the static offset.
  const auto& f = last.wrench.force;
  const auto& o = classifier_->offset();
  const double d[3] = {f.x - o[6], f.y - o[7], f.z - o[8]};
  out.magnitude = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (out.magnitude > 0) {
    out.direction.x = d[0] / out.magnitude;
    out.direction.y = d[1] / out.magnitude;
    out.direction.z = d[2] / out.magnitude;
  }
  if (pub_->publish(out)) {
    count_out();
  } else {
    count_dropped();
  }
  HRC_LOG_INFO(log(), "contact {} (confidence {:.3f}, |F| {:.1f} N)", contact_class_names()[static_cast<std::size_t>(p.type)],
               p.confidence, out.magnitude);
}

}  // namespace hrc::force_torque
