#pragma once
/// @file participant.hpp
/// The vendor-neutral entry point: a Participant creates typed publishers and subscribers.
///
///   auto part = hrc::comm::Participant::create(cfg);
///   auto pub  = part.value()->create_publisher<hrc_robot::msg::JointState>("robot/joint_states", qos::state_latched());
///   auto sub  = part.value()->create_subscriber<hrc_robot::msg::JointState>("robot/joint_states", qos::state_latched(),
///       [](const auto& msg, const SampleInfo&) { ... });
#include <memory>
#include <string>
#include <string_view>

#include "hrc/comm/detail/seam.hpp"
#include "hrc/comm/participant_config.hpp"
#include "hrc/comm/publisher.hpp"
#include "hrc/comm/subscriber.hpp"

namespace hrc::comm {

class Participant {
 public:
  /// Joins the domain with the configured vendor and profile.
  static Result<std::shared_ptr<Participant>> create(const ParticipantConfig& config);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const ParticipantConfig& config() const { return config_; }
  Vendor vendor() const { return config_.vendor; }
  Guid guid() const { return backend_->guid(); }
  /// For common/ only (discovery on this participant).
  const detail::Backend& detail_backend() const { return *backend_; }

  /// ROS 2 naming: "a/b" -> "rt/<ns>/a/b"; "/a/b" -> "rt/a/b".
  std::string resolve_topic(std::string_view name) const;

  template <DdsType T>
  Result<Publisher<T>> create_publisher(std::string_view topic, const Qos& qos, PublisherListener listener = {}) {
    auto w = backend_->create_writer(resolve_topic(topic), detail::type_ops<T>(), qos, std::move(listener));
    if (!w) return w.error();
    return Publisher<T>(std::move(w).value());
  }

  /// Subscriber delivering each sample to `on_data` on a vendor thread. Exceptions from the callback are
  /// caught and counted, never propagated into the vendor.
  template <DdsType T>
  Result<Subscriber<T>> create_subscriber(std::string_view topic, const Qos& qos,
                                          typename Subscriber<T>::Callback on_data,
                                          SubscriberListener listener = {}) {
    auto state = std::make_shared<typename Subscriber<T>::State>();
    detail::DataCallback cb;
    if (on_data) {
      cb = [state, f = std::move(on_data)](const void* s, const SampleInfo& info) {
        try {
          f(*static_cast<const T*>(s), info);
        } catch (...) {
          state->callback_errors.fetch_add(1);
        }
      };
    }
    auto r = backend_->create_reader(resolve_topic(topic), detail::type_ops<T>(), qos, std::move(cb),
                                     std::move(listener));
    if (!r) return r.error();
    return Subscriber<T>(std::move(r).value(), std::move(state));
  }

  /// Subscriber without a callback: read it with take().
  template <DdsType T>
  Result<Subscriber<T>> create_subscriber(std::string_view topic, const Qos& qos) {
    return create_subscriber<T>(topic, qos, typename Subscriber<T>::Callback{}, SubscriberListener{});
  }

 private:
  Participant(ParticipantConfig config, std::unique_ptr<detail::Backend> backend);
  ParticipantConfig config_;
  std::unique_ptr<detail::Backend> backend_;
};

}  // namespace hrc::comm
