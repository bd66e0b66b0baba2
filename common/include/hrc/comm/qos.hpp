#pragma once
/// @file qos.hpp
/// QoS as a value type (in the spirit of rclcpp's QoS and cyclonedds-cxx's policy classes).
/// Each backend converts it to its vendor type in one file.
#include <chrono>
#include <cstdint>
#include <optional>

namespace hrc::comm {

enum class Reliability { BestEffort, Reliable };
enum class Durability { Volatile, TransientLocal };
enum class History { KeepLast, KeepAll };

/// The QoS policies hrc uses, with builder-style setters: `Qos::keep_last(5).reliable().transient_local()`.
struct Qos {
  Reliability reliability{Reliability::Reliable};
  Durability durability{Durability::Volatile};
  History history{History::KeepLast};
  std::int32_t depth{10};  ///< history depth for KeepLast, 1..100000
  /// Expected maximum period between samples of an instance; a reader reports a missed deadline.
  std::optional<std::chrono::nanoseconds> deadline;
  /// Automatic liveliness lease: a reader reports a writer gone when it has not been heard of for this long.
  std::optional<std::chrono::nanoseconds> liveliness_lease;

  static Qos keep_last(std::int32_t n) { Qos q; q.history = History::KeepLast; q.depth = n; return q; }
  static Qos keep_all() { Qos q; q.history = History::KeepAll; return q; }
  Qos& reliable() { reliability = Reliability::Reliable; return *this; }
  Qos& best_effort() { reliability = Reliability::BestEffort; return *this; }
  Qos& transient_local() { durability = Durability::TransientLocal; return *this; }
  Qos& durability_volatile() { durability = Durability::Volatile; return *this; }
  Qos& with_deadline(std::chrono::nanoseconds d) { deadline = d; return *this; }
  Qos& with_liveliness(std::chrono::nanoseconds lease) { liveliness_lease = lease; return *this; }
  bool operator==(const Qos&) const = default;
};

}  // namespace hrc::comm
