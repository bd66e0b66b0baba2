#pragma once
/// @file qos_profiles.hpp
/// Named QoS profiles by intent. Every profile sets an automatic liveliness lease so that a reader
/// notices a killed writer within the lease on either vendor (../shared/DDS-INTEROP.md §2).
#include <chrono>

#include "hrc/comm/qos.hpp"

namespace hrc::comm::qos {

using namespace std::chrono_literals;

/// Default liveliness lease of the profiles below.
inline constexpr std::chrono::milliseconds kDefaultLease{500};

/// High-rate sensor data: best effort, keep last 5; a late or lost sample is replaced by the next.
inline Qos sensor_stream() { return Qos::keep_last(5).best_effort().with_liveliness(kDefaultLease); }
/// State that a late joiner must see: reliable, transient local, keep last 1 per instance.
inline Qos state_latched(std::int32_t depth = 1) {
  return Qos::keep_last(depth).reliable().transient_local().with_liveliness(kDefaultLease);
}
/// Commands to actuators: reliable, keep last 10, with a deadline the reader enforces.
inline Qos command(std::chrono::nanoseconds deadline = 200ms) {
  return Qos::keep_last(10).reliable().with_deadline(deadline).with_liveliness(kDefaultLease);
}
/// Discrete events: reliable, keep last 100, none lost while matched.
inline Qos event() { return Qos::keep_last(100).reliable().with_liveliness(kDefaultLease); }

}  // namespace hrc::comm::qos
