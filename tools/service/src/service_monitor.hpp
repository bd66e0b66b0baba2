#pragma once
/// @file service_monitor.hpp
/// The services seen on system/heartbeat and system/health, and when one counts as LOST.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hrc/comm/status.hpp"
#include "hrc_idl/system.hpp"

namespace hrc::cli {

/// What is known about one service (one heartbeat instance).
struct ServiceView {
  std::array<std::uint8_t, 16> service_id{};
  std::string name;
  hrc_system::msg::ServiceState state{};
  std::uint64_t seq{0};
  std::uint32_t uptime_s{0};
  std::uint32_t pid{0};             ///< the process sending it, on `host`
  std::string host;
  std::uint64_t incarnation{0};     ///< random at each start of that process
  std::int64_t started_ns{0};       ///< its start, wall clock
  std::uint32_t restarts{0};        ///< new incarnations seen since this tool started watching
  std::int64_t last_heartbeat_ns{0};  ///< wall clock: the writer's source timestamp, else the receive time
  std::optional<double> period_s;     ///< estimated from consecutive heartbeats
  std::optional<hrc_system::msg::Health> health;
  bool lost{false};
  double age_s{0};
  comm::Guid writer{};            ///< its heartbeat writer, as the samples name it
  std::int64_t writer_lost_ns{0};  ///< when that writer was reported lost (0: not since its last heartbeat)
  /// Another live process sending heartbeats under this name: started later (it stops by itself,
  /// docs/architecture.md "Services"), or a restart whose predecessor has not been silent long
  /// enough yet to tell. Its pid, host, started_ns, state and last_heartbeat_ns are set.
  std::shared_ptr<const ServiceView> twin;
};

/// Collects heartbeats and health samples (thread safe: called from DDS threads).
class ServiceMonitor {
 public:
  /// @param default_period_s assumed heartbeat period until two heartbeats of a service were seen.
  explicit ServiceMonitor(double default_period_s) : default_period_s_(default_period_s) {}

  void on_heartbeat(const hrc_system::msg::Heartbeat& hb, const comm::SampleInfo& info, std::int64_t now_ns);
  void on_health(const hrc_system::msg::Health& h);
  /// A heartbeat writer stopped being alive; `alive_writers` is how many remain. `writer` names it
  /// (LivelinessStatus::last_publication): the service it sent for is LOST at once. Unnamed (all
  /// zero), every service without a heartbeat since is LOST at once if no writer is left alive,
  /// else after 1.5 periods.
  void on_writer_lost(std::int32_t alive_writers, std::int64_t now_ns, const comm::Guid& writer = {});

  /// Every service, sorted by name, with age and LOST evaluated at `now_ns`: LOST when the last heartbeat
  /// is older than 3 periods, or when its writer was lost after it (on_writer_lost).
  /// Two processes under one name: while both send heartbeats, the one started first is the service
  /// and the other its `twin`; a newer one replaces the view (one more restart) once the older one
  /// ended (FINALIZED, ERROR) or fell silent (1.5 periods, or a writer lost) while the newer one beats.
  std::vector<ServiceView> snapshot(std::int64_t now_ns) const;

 private:
  using Key = std::array<std::uint8_t, 16>;
  mutable std::mutex m_;
  std::map<Key, ServiceView> services_;
  std::map<Key, ServiceView> twins_;  // the other process under the same name, if any
  std::map<Key, std::map<std::uint64_t, hrc_system::msg::Health>> health_;  // by incarnation
  double default_period_s_;
  std::optional<std::int64_t> writer_lost_ns_;
  std::int32_t alive_after_loss_{1};

  /// Applies the two-process rule of snapshot() to one service and its twin.
  void settle(ServiceView& s, std::optional<ServiceView>& twin, std::int64_t now_ns) const;
};

/// "LOST" or the reported state without its "SERVICE_" prefix ("ACTIVE").
std::string display_state(const ServiceView& s);
nlohmann::json to_json(const ServiceView& s);
/// The table of `hrc-service status` / `list`.
std::string format_table(const std::vector<ServiceView>& services, bool with_health);

}  // namespace hrc::cli
