// hrc-service: the services of the cell from their heartbeats and health. Reference: docs/cli.md.
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "cli_support.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "service_monitor.hpp"

using namespace hrc;
using namespace hrc::cli;
using hrc_system::msg::Health;
using hrc_system::msg::Heartbeat;

namespace {

constexpr const char* kTool = "hrc-service";

constexpr const char* kUsageText = R"(usage: hrc-service <command> [options]

commands:
  list    [--timeout-ms 1500] [--json]
          the services that publish heartbeats: name, state, seq, uptime, age of the last heartbeat
  status  [<name>] [--timeout-ms 1500] [--watch [--interval-ms 1000] [--count N]] [--json]
          [--period-s 2]
          list plus health: samples in/out/dropped, errors, last error; <name> selects one service

Heartbeats (system/heartbeat) and health (system/health) are read with state QoS, so the last value
of every live service arrives at once. A service is LOST when its last heartbeat is older than 3 heartbeat
periods (estimated from consecutive heartbeats; --period-s until then) or when its writer is lost.
Only services seen by this process can become LOST: a service gone before it started is not listed.
--watch reprints every --interval-ms (--count N refreshes, default until interrupted); with --json
each refresh is one line holding a JSON array.

The participant follows HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE and HRC_DDS_PROFILE.
exit codes: 0 ok, 1 failure (status <name>: no such service), 2 usage, 3 DDS unavailable
)";

struct Options {
  long long timeout_ms{1500};
  long long interval_ms{1000};
  long long count{0};
  double period_s{2.0};
  bool json{false};
  bool watch{false};
  std::string name;
};

int print(const ServiceMonitor& monitor, const Options& o, bool with_health) {
  auto all = monitor.snapshot(wall_now_ns());
  std::vector<ServiceView> shown;
  for (auto& s : all) {
    if (o.name.empty() || s.name == o.name) shown.push_back(std::move(s));
  }
  if (o.json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : shown) a.push_back(to_json(s));
    std::printf("%s\n", a.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    std::fputs(format_table(shown, with_health).c_str(), stdout);
  }
  std::fflush(stdout);
  return !o.name.empty() && shown.empty() ? kFailure : kOk;
}

int run(const Options& o, bool with_health) {
  int code = kOk;
  auto part = make_participant(kTool, code);
  if (!part) return code;
  ServiceMonitor monitor(o.period_s);
  comm::SubscriberListener listener;
  listener.on_writer_lost = [&monitor](const comm::LivelinessStatus& st) {
    monitor.on_writer_lost(st.alive_count, wall_now_ns(), st.last_publication);
  };
  auto hb = part->create_subscriber<Heartbeat>(
      "system/heartbeat", comm::qos::state_latched(),
      [&monitor](const Heartbeat& m, const comm::SampleInfo& info) { monitor.on_heartbeat(m, info, wall_now_ns()); },
      listener);
  auto health = part->create_subscriber<Health>(
      "system/health", comm::qos::state_latched(),
      [&monitor](const Health& m, const comm::SampleInfo&) { monitor.on_health(m); });
  if (!hb || !health) {
    std::fprintf(stderr, "%s: cannot subscribe: %s\n", kTool, (!hb ? hb.error() : health.error()).message.c_str());
    return kUnavailable;
  }
  install_stop_signals();
  auto sleep_for = [](long long ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (!stop_requested() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  sleep_for(o.timeout_ms);
  if (!o.watch) return print(monitor, o, with_health);
  for (long long i = 0; !stop_requested() && (o.count == 0 || i < o.count); ++i) {
    if (i > 0) sleep_for(o.interval_ms);
    if (!o.json) std::printf("\n");
    code = print(monitor, o, with_health);
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsageText, argc < 2 ? stderr : stdout);
    return argc < 2 ? kUsage : kOk;
  }
  const std::string cmd = argv[1];
  if (cmd != "list" && cmd != "status") return usage_error(kTool, "unknown command '" + cmd + "'");
  std::vector<OptSpec> specs = {{"timeout-ms"}, {"json", false}, {"period-s"}};
  if (cmd == "status") specs.insert(specs.end(), {{"watch", false}, {"interval-ms"}, {"count"}});
  auto args = parse_args(argc, argv, 2, specs);
  if (!args) return usage_error(kTool, args.error().message);
  if (args->has("help")) {
    std::fputs(kUsageText, stdout);
    return kOk;
  }
  Options o;
  auto timeout = args->get_int("timeout-ms", 1500, 0, 3600000);
  auto interval = args->get_int("interval-ms", 1000, 10, 3600000);
  auto count = args->get_int("count", 0, 0, 1LL << 40);
  auto period = args->get_double("period-s", 2.0, 0.001, 3600.0);
  for (const auto* r : {&timeout, &interval, &count}) {
    if (!*r) return usage_error(kTool, r->error().message);
  }
  if (!period) return usage_error(kTool, period.error().message);
  if (args->positional.size() > (cmd == "status" ? 1u : 0u)) return usage_error(kTool, "too many arguments");
  o.timeout_ms = *timeout;
  o.interval_ms = *interval;
  o.count = *count;
  o.period_s = *period;
  o.json = args->has("json");
  o.watch = args->has("watch");
  if (!args->positional.empty()) o.name = args->positional[0];
  try {
    return run(o, cmd == "status");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kTool, e.what());
    return kFailure;
  }
}
