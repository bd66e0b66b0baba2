#pragma once
/// @file service_node.hpp
/// The base of every hrc service process (in the spirit of rclcpp_lifecycle): configuration, structured
/// logging, a health heartbeat at a fixed rate, DDS liveliness, lifecycle hooks and clean shutdown.
///
///   class MocapNode : public hrc::service::ServiceNode {
///     CallbackReturn on_configure(hrc::config::Reader& cfg) override { cfg.read("rate_hz", rate_, 1.0, 500.0); ... }
///     CallbackReturn on_activate() override { pub_ = participant().create_publisher<...>(...); ... }
///   };
///   int main(int argc, char** argv) { return hrc::service::run(argc, argv, std::make_unique<MocapNode>("mocap")); }
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hrc/comm/participant.hpp"
#include "hrc/config/reader.hpp"
#include "hrc/log/logger.hpp"

namespace hrc::service {

/// Outcome of a lifecycle hook (rclcpp_lifecycle's CallbackReturn).
enum class CallbackReturn { Success, Failure, Error };

/// Process exit codes shared with hrc-launch (docs/launch.md; the same values as
/// hrc/launch/exit_codes.hpp, which the launcher reads).
namespace exit_code {
inline constexpr int kOk = 0;
inline constexpr int kRuntimeFailure = 1;
inline constexpr int kUsage = 2;
inline constexpr int kDependencyUnavailable = 3;
/// Another process holds this one's role (the same service name, or the same task instance).
inline constexpr int kConflict = 4;
}  // namespace exit_code

/// Lifecycle states, as published in the heartbeat. Standby: configured, not activated, while an
/// older process runs under the same name (service.standby).
enum class State { Unconfigured, Inactive, Active, Degraded, Finalized, Error, Standby };
const char* to_string(State s);

class ServiceNode {
 public:
  using CallbackReturn = hrc::service::CallbackReturn;
  explicit ServiceNode(std::string name);
  virtual ~ServiceNode();
  ServiceNode(const ServiceNode&) = delete;
  ServiceNode& operator=(const ServiceNode&) = delete;

  const std::string& name() const { return name_; }
  State state() const { return state_.load(); }

  // --- lifecycle hooks, called in this order by run() ---
  /// Read the service's own settings; unknown keys are reported by the framework after this returns.
  virtual CallbackReturn on_configure(config::Reader& cfg) { (void)cfg; return CallbackReturn::Success; }
  /// Create publishers/subscribers and start work.
  virtual CallbackReturn on_activate() { return CallbackReturn::Success; }
  virtual CallbackReturn on_deactivate() { return CallbackReturn::Success; }
  virtual void on_shutdown() {}
  /// Called periodically (tick_hz) on the main thread while Active or Degraded.
  virtual void on_tick() {}

  // --- for subclasses ---
  comm::Participant& participant();
  const log::Logger& log() const { return log_; }
  void count_in(std::uint64_t n = 1) { samples_in_ += n; }
  void count_out(std::uint64_t n = 1) { samples_out_ += n; }
  void count_dropped(std::uint64_t n = 1) { samples_dropped_ += n; }
  /// Records an error for the health report (and logs it).
  void report_error(const std::string& message);
  /// Degraded: still running, but a dependency is missing or a fault was detected.
  void set_degraded(bool degraded, const std::string& reason = {});
  /// A readiness condition (typically "my required topics are matched", see DDS-INTEROP.md §2): the
  /// service declares itself Active only once every condition holds, Inactive until then.
  void require(std::string what, std::function<bool()> ready);
  /// Ticks per second of on_tick (default 10; set in on_configure).
  void set_tick_hz(double hz) { tick_hz_ = hz; }
  /// Why a service stops on its own.
  enum class Failure {
    Fault,     ///< it cannot go on: exit_code::kRuntimeFailure
    Conflict,  ///< another process holds its role: exit_code::kConflict (a restart cannot help)
  };
  /// Records the reason (as report_error), and run() stops the service after the current tick
  /// (on_deactivate, on_shutdown, state Error) and returns the kind's exit code, so that a
  /// launcher or supervisor sees it. The first call decides the kind.
  void fail(const std::string& reason, Failure kind = Failure::Fault);
  bool failed() const { return failed_.load(); }
  /// The exit code run() returns for the failure (kOk while not failed).
  int failure_exit_code() const;

  struct Counters {
    std::uint64_t in, out, dropped, errors;
    std::string last_error;
  };
  Counters counters() const;

 private:
  friend int run(int argc, char** argv, std::unique_ptr<ServiceNode> node);
  friend class Runner;
  std::string name_;
  log::Logger log_;
  std::atomic<State> state_{State::Unconfigured};
  std::shared_ptr<comm::Participant> participant_;
  std::atomic<std::uint64_t> samples_in_{0}, samples_out_{0}, samples_dropped_{0}, errors_{0};
  std::atomic<bool> failed_{false};
  std::atomic<Failure> failure_{Failure::Fault};
  mutable std::mutex mutex_;
  std::string last_error_;
  bool degraded_{false};
  std::vector<std::pair<std::string, std::function<bool()>>> requirements_;
  double tick_hz_{10.0};
};

/// Parses the command line (--config, --set, --dds, --domain, --namespace, --profile, --heartbeat-hz,
/// --help), builds the participant, drives the lifecycle until SIGINT/SIGTERM, returns the exit code.
int run(int argc, char** argv, std::unique_ptr<ServiceNode> node);

/// The 16-byte key of a service's heartbeat: a hash of its name, stable across restarts, so that a
/// restarted service updates the same instance.
std::array<std::uint8_t, 16> service_id(const std::string& name);

}  // namespace hrc::service
