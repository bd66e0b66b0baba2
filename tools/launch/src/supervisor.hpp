#pragma once
/// @file supervisor.hpp
/// The event loop of hrc-launch: starts the planned processes in order, prefixes their output,
/// restarts them per policy, and stops them in reverse order on SIGINT/SIGTERM.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hrc/launch/deployment.hpp"
#include "hrc/launch/plan.hpp"
#include "hrc/launch/state_file.hpp"

namespace hrc::launch::tool {

/// Run-time settings of the supervisor.
struct SupervisorOptions {
  Millis grace{5000};                     ///< SIGTERM -> SIGKILL delay per service when stopping
  std::filesystem::path state_file;       ///< written on every change
  bool color{false};                      ///< colour the [name] prefixes
};

/// One supervised service.
struct Supervised {
  /// Standby: waits to start again because another process holds its role (exit 4, restart:
  /// always); Conflict: done for the same reason (never / on-failure).
  enum class Phase { Running, Backoff, Standby, Stopping, Stopped, Exited, Failed, Conflict, GaveUp };
  explicit Supervised(ProcessSpec process) : spec(std::move(process)), tracker(spec.restart) {}
  ProcessSpec spec;
  RestartTracker tracker;
  Phase phase{Phase::Stopped};
  pid_t pid{0};
  int out_fd{-1};
  std::string partial;          ///< output after the last newline
  TimePoint started{};
  TimePoint deadline{};         ///< restart time (Backoff, Standby) or SIGKILL time (Stopping)
  bool stop_requested{false};
  bool killed{false};
  // A standby retried every backoff_max would print the same conflict on every attempt. After the
  // first, an attempt's output is held until it ends in conflict again (dropped, counted) or runs
  // longer than the conflicting attempts did (shown: it has taken the role, or fails otherwise).
  int standby_attempts{0};                ///< consecutive runs that ended in conflict under always
  Clock::duration longest_conflict{};     ///< the longest of those runs
  TimePoint standby_since{}, standby_logged{};
  bool holding{false};                    ///< this run's output (and its start line) is held
  std::string held;
};

/// Supervises the processes of one deployment until they are all done or a stop is requested.
class Supervisor {
 public:
  Supervisor(const Deployment& deployment, std::vector<ProcessSpec> plan, SupervisorOptions options);
  /// Runs to the end; returns the launcher's exit code (0, or 1 when a service failed or gave up).
  int run();

 private:
  void start(Supervised& s);
  void on_exit(Supervised& s, int wait_status);
  void remove_container(Supervised& s);
  void reap();
  void read_output(Supervised& s, bool drain);
  void emit_lines(Supervised& s, bool flush_partial);
  /// Ends a standby: shows the held output (if any) under a line saying `why`, and resets the count.
  void release_held(Supervised& s, const std::string& why);
  void on_standby(Supervised& s, const std::string& head, const Decision& d, TimePoint now);
  TimePoint hold_deadline(const Supervised& s) const;
  void handle_signal(int sig);
  void advance_timers();
  void advance_shutdown();
  bool finished() const;
  int poll_timeout_ms() const;
  void write_state(bool active = true);
  void log(const std::string& line);
  std::string launch_line(const std::string& line) const;

  std::string deployment_name_;
  SupervisorOptions options_;
  std::vector<Supervised> services_;
  bool shutting_down_{false};
  int interrupts_{0};
};

}  // namespace hrc::launch::tool
