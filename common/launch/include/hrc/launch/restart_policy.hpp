#pragma once
/// @file restart_policy.hpp
/// When to restart a service process: pure logic, time is passed in (no clock inside).
/// Semantics follow OTP supervisors: a restart intensity (at most max_restarts within a sliding
/// window of period), plus exponential backoff between restarts as in systemd's RestartSec stepping.
///
/// @par External documentation
/// Erlang/OTP Design Principles, "Supervisor Behaviour": restart intensity and period.
/// https://www.erlang.org/doc/design_principles/sup_princ.html
#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <string_view>

#include "hrc/launch/exit_codes.hpp"

namespace hrc::launch {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;
using Millis = std::chrono::milliseconds;

/// Which exits lead to a restart.
enum class RestartMode {
  Never,      ///< never restart
  OnFailure,  ///< restart on non-zero exit or death by a signal the launcher did not send
  Always,     ///< also restart after exit 0
};

/// "never", "on-failure" or "always".
std::string_view to_string(RestartMode mode);
/// Parses "never" | "on-failure" | "always".
std::optional<RestartMode> parse_restart_mode(std::string_view text);

/// Restart policy of one service (deployment fields restart, max_restarts, period_s, backoff_*).
struct RestartPolicy {
  RestartMode mode{RestartMode::OnFailure};
  int max_restarts{5};               ///< restarts allowed within `period`; 0..1000
  Millis period{Millis{60'000}};     ///< intensity window; a run longer than this resets backoff
  Millis backoff_initial{Millis{200}};  ///< delay before the first restart
  Millis backoff_max{Millis{5000}};     ///< cap of the doubling delay
};

/// How a process ended.
struct Termination {
  int exit_code{0};            ///< valid when signal == 0
  int signal{0};               ///< terminating signal, 0 when the process exited
  bool requested_stop{false};  ///< the launcher itself asked the process to stop
  /// The failure test of on-failure: non-zero exit or a signal, unless the launcher asked for it.
  bool failed() const { return !requested_stop && (signal != 0 || exit_code != 0); }
  /// Exit 4: another process holds the role (exit_codes.hpp, kConflict).
  bool conflict() const { return !requested_stop && signal == 0 && exit_code == exit_code::kConflict; }
};

/// What to do after an exit.
struct Decision {
  enum class Action {
    Restart,  ///< start again after `delay`
    Done,     ///< the policy does not restart this exit (never, clean exit, requested stop)
    GiveUp,   ///< the restart intensity is exhausted
    Standby,  ///< another process holds the role (exit 4) and the mode is always: start again
              ///< after `delay` (backoff_max), a retry not counted against the intensity
  };
  Action action{Action::Done};
  Millis delay{0};    ///< for Restart
  int restart{0};     ///< for Restart: number of this restart within the window (1-based)
  std::string reason; ///< human-readable, for Done, GiveUp and Standby
};

/// Tracks one service's starts and exits and applies its RestartPolicy.
/// A conflict (exit 4) is not a failure a restart can cure: under never and on-failure it is done;
/// under always the service waits as a standby, retried every backoff_max without limit, so that it
/// takes the role when the other process ends (on another machine, for example).
class RestartTracker {
 public:
  explicit RestartTracker(RestartPolicy policy) : policy_(policy) {}

  /// Records that the process (re)started at `now`.
  void on_start(TimePoint now);
  /// Decides what to do about an exit at `now` (call on_start first).
  Decision on_exit(const Termination& how, TimePoint now);

  /// Restarts within the current window, as counted at the last exit.
  int restarts_in_window() const { return static_cast<int>(window_.size()); }
  /// Total restarts decided since construction.
  int total_restarts() const { return total_; }
  const RestartPolicy& policy() const { return policy_; }

 private:
  bool wants_restart(const Termination& how) const;
  Millis next_delay();

  RestartPolicy policy_;
  std::optional<TimePoint> started_;
  std::deque<TimePoint> window_;  ///< times of restarts within the last period
  int consecutive_{0};            ///< restarts since the last long run (drives backoff)
  int total_{0};
};

}  // namespace hrc::launch
