// The process driver of a service: options, configuration, participant, lifecycle, heartbeat, signals.
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <string>
#include <vector>

#include "hrc/comm/qos_profiles.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/system.hpp"

namespace hrc::service {
namespace {

using Clock = std::chrono::steady_clock;
using hrc_system::msg::Heartbeat;
using hrc_system::msg::Health;
using hrc_system::msg::ServiceState;

struct Options {
  std::string config_file;
  std::vector<std::string> overrides;
  std::optional<std::string> dds, ns, profile, name;
  std::optional<int> domain;
  double heartbeat_hz{2.0};
  bool help{false};
};

void print_help(const std::string& prog, const std::string& service) {
  std::printf(
      "usage: %s [options]\n"
      "Runs the hrc '%s' service until SIGINT or SIGTERM.\n\n"
      "options:\n"
      "  --config FILE       YAML configuration (defaults are embedded; unknown keys are errors)\n"
      "  --set KEY=VALUE     override one setting, e.g. --set dds.domain_id=3 (repeatable)\n"
      "  --dds VENDOR        fastdds | cyclonedds (default: $HRC_DDS, else cyclonedds)\n"
      "  --domain N          DDS domain id 0..232 (default: $HRC_DOMAIN_ID, else 0)\n"
      "  --namespace NS      topic namespace: topics are rt/NS/... (default: $HRC_NAMESPACE, else hrc)\n"
      "  --profile P         DDS profile: localhost | lan | multihost | FILE (default: localhost)\n"
      "  --name NAME         instance name in heartbeats and logs (default: $HRC_SERVICE_NAME, else %s)\n"
      "  --heartbeat-hz HZ   heartbeat rate 0.2..50 (default 2)\n"
      "  -h, --help          this help\n\n"
      "One process per name: a second one under the same --name, domain and namespace stops (exit 4)\n"
      "within service.twin_wait_s (default 1 s) and names the first; with --set service.standby=true it\n"
      "waits instead (state STANDBY) and takes over when the first ends.\n\n"
      "exit codes: 0 clean stop, 1 runtime failure, 2 usage or configuration error, 3 DDS unavailable,\n"
      "4 another process runs under this name\n",
      prog.c_str(), service.c_str(), service.c_str());
}

std::optional<std::string> parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      (void)what;
      return std::string(argv[++i]);
    };
    std::optional<std::string> v;
    if (a == "-h" || a == "--help") o.help = true;
    else if (a == "--config") { if (!(v = value("FILE"))) return a + " needs a file"; o.config_file = *v; }
    else if (a == "--set") { if (!(v = value("KEY=VALUE"))) return a + " needs KEY=VALUE"; o.overrides.push_back(*v); }
    else if (a == "--dds") { if (!(v = value("VENDOR"))) return a + " needs fastdds or cyclonedds"; o.dds = v; }
    else if (a == "--namespace") { if (!(v = value("NS"))) return a + " needs a namespace"; o.ns = v; }
    else if (a == "--profile") { if (!(v = value("P"))) return a + " needs a profile"; o.profile = v; }
    else if (a == "--name") { if (!(v = value("NAME"))) return a + " needs a name"; o.name = v; }
    else if (a == "--domain") {
      if (!(v = value("N"))) return a + " needs a number";
      char* end = nullptr;
      const long d = std::strtol(v->c_str(), &end, 10);
      if (*end || d < 0 || d > 232) return "--domain " + *v + " is not an integer in 0..232";
      o.domain = static_cast<int>(d);
    } else if (a == "--heartbeat-hz") {
      if (!(v = value("HZ"))) return a + " needs a rate";
      char* end = nullptr;
      o.heartbeat_hz = std::strtod(v->c_str(), &end);
      if (*end || o.heartbeat_hz < 0.2 || o.heartbeat_hz > 50) return "--heartbeat-hz " + *v + " is not in 0.2..50";
    } else {
      return "unknown option '" + a + "' (see --help)";
    }
  }
  return std::nullopt;
}

ServiceState to_idl(State s) {
  switch (s) {
    case State::Unconfigured: return ServiceState::SERVICE_UNCONFIGURED;
    case State::Inactive: return ServiceState::SERVICE_INACTIVE;
    case State::Active: return ServiceState::SERVICE_ACTIVE;
    case State::Degraded: return ServiceState::SERVICE_DEGRADED;
    case State::Finalized: return ServiceState::SERVICE_FINALIZED;
    case State::Error: return ServiceState::SERVICE_ERROR;
    case State::Standby: return ServiceState::SERVICE_STANDBY;
  }
  return ServiceState::SERVICE_UNKNOWN;
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::uint64_t rss_bytes() {
  std::ifstream in("/proc/self/statm");
  std::uint64_t pages = 0, rss = 0;
  in >> pages >> rss;
  return rss * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

/// Another process that sends heartbeats under this service's name.
struct Twin {
  std::uint32_t pid{0};
  std::string host;
  std::int64_t started_ns{0};
  ServiceState state{ServiceState::SERVICE_UNKNOWN};
  int beats{0};
  Clock::time_point last{};
  std::optional<ServiceState> told;  // the state it had when it was last mentioned in the log
  comm::Guid writer{};  // its heartbeat writer, as the samples name it
  bool lost{false};     // that writer's liveliness was lost (killed, hung) since its last heartbeat
};

std::string host_name() {
  char host[256] = "?";
  (void)gethostname(host, sizeof host - 1);
  return host;
}

std::uint64_t random_incarnation() {
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(wall_ns());
}

}  // namespace

class Runner {
 public:
  Runner(ServiceNode& node, double heartbeat_hz) : node_(node), heartbeat_period_(1.0 / heartbeat_hz) {}

  Status start_heartbeat() {
    auto hb = node_.participant().create_publisher<Heartbeat>("system/heartbeat", comm::qos::state_latched());
    if (!hb) return hb.error();
    // Every service reads the heartbeats too, to find another process running under its name. A
    // lost writer (liveliness lease, 500 ms) ends a twin at once, not only 3 periods after its
    // last heartbeat.
    comm::SubscriberListener lost;
    lost.on_writer_lost = [this](const comm::LivelinessStatus& s) { on_writer_lost(s.last_publication); };
    auto others = node_.participant().create_subscriber<Heartbeat>(
        "system/heartbeat", comm::qos::state_latched(),
        [this](const Heartbeat& h, const comm::SampleInfo& info) { on_heartbeat(h, info); }, lost);
    if (!others) return others.error();
    others_.emplace(std::move(others).value());
    auto health = node_.participant().create_publisher<Health>("system/health", comm::qos::state_latched());
    if (!health) return health.error();
    heartbeat_.emplace(std::move(hb).value());
    health_.emplace(std::move(health).value());
    return {};
  }

  void publish(Clock::time_point now, bool force = false) {
    if (!heartbeat_) return;
    const double since = std::chrono::duration<double>(now - last_beat_).count();
    if (!force && since < heartbeat_period_) return;
    last_beat_ = now;
    const auto id = service_id(node_.name());
    Heartbeat hb;
    std::copy(id.begin(), id.end(), hb.service_id.begin());
    stamp(hb.header);
    hb.name = node_.name().substr(0, 64);
    hb.state = to_idl(node_.state());
    hb.seq = ++seq_;
    hb.uptime_s = static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::seconds>(now - started_).count());
    hb.incarnation = incarnation_;
    hb.started_ns = started_ns_;
    hb.pid = static_cast<std::uint32_t>(::getpid());
    hb.host = host_.substr(0, 64);
    (void)heartbeat_->publish(hb);

    const auto c = node_.counters();
    Health h;
    std::copy(id.begin(), id.end(), h.service_id.begin());
    h.header = hb.header;
    h.name = hb.name;
    h.state = hb.state;
    h.samples_in = c.in;
    h.samples_out = c.out;
    h.samples_dropped = c.dropped;
    h.error_count = c.errors;
    const double cpu = cpu_seconds();
    h.cpu_percent = since > 0 && last_cpu_ > 0 ? static_cast<float>(100.0 * (cpu - last_cpu_) / since) : 0.0f;
    last_cpu_ = cpu;
    h.rss_bytes = rss_bytes();
    h.last_error = c.last_error;
    {
      std::lock_guard<std::mutex> lock(node_.mutex_);
      h.waiting_for = waiting_for_.substr(0, 128);
    }
    h.incarnation = incarnation_;
    (void)health_->publish(h);
  }

  /// Inactive -> Active once every readiness condition holds; Active <-> Degraded follows set_degraded.
  void update_state() {
    std::lock_guard<std::mutex> lock(node_.mutex_);
    const State s = node_.state_.load();
    if (s == State::Inactive) {
      for (const auto& [what, ready] : node_.requirements_) {
        if (!ready()) {
          waiting_for_ = what;
          return;
        }
      }
      waiting_for_.clear();
      node_.state_ = node_.degraded_ ? State::Degraded : State::Active;
      HRC_LOG_INFO(node_.log_, "ready ({} readiness conditions hold)", node_.requirements_.size());
    } else if (s == State::Active && node_.degraded_) {
      node_.state_ = State::Degraded;
    } else if (s == State::Degraded && !node_.degraded_) {
      node_.state_ = State::Active;
    }
  }

  /// A live process that sends heartbeats under this name and started before this one (its start,
  /// then its incarnation, decides, so both sides agree): "pid N on host H, started T", else "".
  /// One that started later is mentioned once; it stops by itself, or stands by.
  std::string older_twin(Clock::time_point now) {
    const auto fresh = std::chrono::duration<double>(std::max(3.0, 3 * heartbeat_period_));
    std::lock_guard<std::mutex> lock(twins_mutex_);
    for (auto& [incarnation, t] : twins_) {
      // Lost: its writer's liveliness lapsed, and no heartbeat came for a period (at least 0.5 s).
      const bool gone = t.lost && now - t.last > std::chrono::duration<double>(std::max(0.5, heartbeat_period_));
      const bool live = t.beats >= 1 && !gone && now - t.last < fresh &&
                        t.state != ServiceState::SERVICE_FINALIZED && t.state != ServiceState::SERVICE_ERROR;
      if (!live) continue;
      const std::string who = "pid " + std::to_string(t.pid) + " on host " + t.host + ", started " + log::iso_time(t.started_ns);
      const bool older = t.started_ns < started_ns_ || (t.started_ns == started_ns_ && incarnation < incarnation_);
      if (older) return who;
      if (t.told == t.state) continue;
      if (t.state == ServiceState::SERVICE_STANDBY)
        HRC_LOG_INFO(node_.log_, "a standby of service '{}' runs ({}); it takes over when this one ends", node_.name(), who);
      else
        HRC_LOG_WARN(node_.log_, "another process claims to be service '{}' ({}); it started later and stops", node_.name(), who);
      t.told = t.state;
    }
    return {};
  }

  /// Why this process must not act as the service while `who` runs.
  std::string conflict_reason(const std::string& who) const {
    const auto& dds = node_.participant().config();
    return "another process runs as service '" + node_.name() + "' in domain " + std::to_string(dds.domain_id) +
           ", namespace '" + dds.ns + "' (" + who + "): two processes must not act as one service, so this one, " +
           "started later, stops; stop one of them, or give this one another --name";
  }

  /// Before the service starts work: waits up to `wait_s` for the heartbeat of a process already
  /// running under this name (latched, so it arrives as soon as discovery matches the two).
  std::string wait_for_twin(double wait_s) {
    const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
    for (;;) {
      if (std::string who = older_twin(Clock::now()); !who.empty()) return who;
      if (Clock::now() >= until) return {};
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  /// service.standby: heartbeats as STANDBY, no work, until no older process of this name is live
  /// (it ended; its heartbeat writer was lost, 500 ms lease, and no heartbeat came for a period; or
  /// its heartbeats stopped for 3 periods, at least 3 s), and at least `wait_s` after
  /// this process started: discovery may show another standby, older than this one, only that late,
  /// and two standbys must not both take over. Returns the stop signal if one came first, else 0.
  int stand_by(std::string who, double wait_s, sigset_t& stop_signals) {
    node_.state_ = State::Standby;
    HRC_LOG_WARN(node_.log_, "standby: service '{}' runs as {}; this one takes over when it ends", node_.name(), who);
    set_waiting_for("the end of " + who + " (standby)");
    publish(Clock::now(), true);
    const auto started = Clock::now();
    const timespec tick{0, 100'000'000};
    const auto discovered = started_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
    while (!(who = older_twin(Clock::now())).empty() || Clock::now() < discovered) {
      if (const int s = sigtimedwait(&stop_signals, nullptr, &tick); s > 0) return s;
      if (!who.empty()) set_waiting_for("the end of " + who + " (standby)");
      publish(Clock::now());
    }
    set_waiting_for({});
    HRC_LOG_WARN(node_.log_, "taking over as service '{}' after {:.1f} s as a standby: the process it stood by for ended",
                 node_.name(), std::chrono::duration<double>(Clock::now() - started).count());
    node_.state_ = State::Inactive;
    return 0;
  }

  void set_waiting_for(std::string what) {
    std::lock_guard<std::mutex> lock(node_.mutex_);
    waiting_for_ = std::move(what);
  }

  void stamp(hrc_common::msg::Header& h) const {
    const auto ns = wall_ns();
    h.stamp.sec = static_cast<std::int32_t>(ns / 1'000'000'000);
    h.stamp.nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000);
    h.source = node_.name().substr(0, 64);
  }

 private:
  void on_writer_lost(const comm::Guid& writer) {
    if (writer == comm::Guid{}) return;
    std::lock_guard<std::mutex> lock(twins_mutex_);
    for (auto& [incarnation, t] : twins_)
      if (t.writer == writer) t.lost = true;
  }

  void on_heartbeat(const Heartbeat& h, const comm::SampleInfo& info) {
    if (h.name != node_.name().substr(0, 64) || h.incarnation == incarnation_) return;
    std::lock_guard<std::mutex> lock(twins_mutex_);
    Twin& t = twins_[h.incarnation];
    t.writer = info.publication;
    t.lost = false;
    t.pid = h.pid;
    t.host = h.host;
    t.started_ns = h.started_ns;
    t.state = h.state;
    ++t.beats;
    t.last = Clock::now();
  }

  ServiceNode& node_;
  double heartbeat_period_;
  const std::uint64_t incarnation_{random_incarnation()};
  const std::int64_t started_ns_{wall_ns()};
  const std::string host_{host_name()};
  std::string waiting_for_;  // Health.waiting_for (under node_.mutex_)
  std::mutex twins_mutex_;
  std::map<std::uint64_t, Twin> twins_;  // by incarnation
  std::optional<comm::Subscriber<Heartbeat>> others_;
  std::optional<comm::Publisher<Heartbeat>> heartbeat_;
  std::optional<comm::Publisher<Health>> health_;
  Clock::time_point started_{Clock::now()}, last_beat_{};
  std::uint64_t seq_{0};
  double last_cpu_{0};
};

int run(int argc, char** argv, std::unique_ptr<ServiceNode> node) {
  log::configure_from_environment();
  const log::Logger& log = node->log_;
  Options opt;
  if (auto err = parse(argc, argv, opt)) {
    std::fprintf(stderr, "%s: %s\n", argv[0], err->c_str());
    return exit_code::kUsage;
  }
  if (opt.help) {
    print_help(argv[0], node->name_);
    return exit_code::kOk;
  }
  if (opt.name) node->name_ = *opt.name;
  else if (const char* n = std::getenv("HRC_SERVICE_NAME"); n && *n) node->name_ = n;
  node->log_ = log::Logger(node->name_);

  // Signals are taken synchronously by the main loop: block them before DDS starts its threads.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  // Configuration: embedded defaults < config file < environment < command line.
  auto reader = config::Reader::load(opt.config_file, opt.overrides);
  if (!reader) {
    HRC_LOG_ERROR(log, "{}", reader.error().message);
    return exit_code::kUsage;
  }
  comm::ParticipantConfig dds;
  std::string vendor = "cyclonedds";
  reader->read_choice("dds.vendor", vendor, {"fastdds", "cyclonedds"});
  reader->read("dds.domain_id", dds.domain_id, 0, 232);
  reader->read("dds.namespace", dds.ns);
  reader->read("dds.profile", dds.profile);
  reader->read("service.heartbeat_hz", opt.heartbeat_hz, 0.2, 50.0);
  // How long to look for another process of this name before starting work (discovery takes
  // about 0.1 s on one idle machine, over 0.5 s on a loaded one or across machines), s.
  double twin_wait_s = 1.0;
  reader->read("service.twin_wait_s", twin_wait_s, 0.0, 10.0);
  // A second process under the name of a running one waits (state STANDBY) instead of stopping,
  // and takes over when that one ends (a hot standby, on another machine for example).
  bool standby = false;
  reader->read("service.standby", standby);
  dds.vendor = comm::parse_vendor(vendor).has_value() ? *comm::parse_vendor(vendor) : comm::Vendor::CycloneDds;
  auto env = comm::config_from_environment(dds);
  if (!env) {
    HRC_LOG_ERROR(log, "{}", env.error().message);
    return exit_code::kUsage;
  }
  dds = *env;
  if (opt.dds) {
    auto v = comm::parse_vendor(*opt.dds);
    if (!v) {
      HRC_LOG_ERROR(log, "--dds: {}", v.error().message);
      return exit_code::kUsage;
    }
    dds.vendor = *v;
  }
  if (opt.domain) dds.domain_id = *opt.domain;
  if (opt.ns) dds.ns = *opt.ns;
  if (opt.profile) dds.profile = *opt.profile;
  dds.name = node->name_;

  auto participant = comm::Participant::create(dds);
  if (!participant) {
    HRC_LOG_ERROR(log, "DDS ({}) unavailable: {}", comm::to_string(dds.vendor), participant.error().message);
    return participant.error().code == ErrorCode::InvalidArgument ? exit_code::kUsage : exit_code::kDependencyUnavailable;
  }
  node->participant_ = *participant;

  auto fail = [&](const char* hook, CallbackReturn r) {
    node->state_ = State::Error;
    HRC_LOG_ERROR(log, "{} {}", hook, r == CallbackReturn::Failure ? "failed" : "raised an error");
    return node->failed() ? node->failure_exit_code() : exit_code::kRuntimeFailure;
  };
  try {
    const CallbackReturn rc = node->on_configure(*reader);
    if (auto st = reader->finish(); !st) {
      HRC_LOG_ERROR(log, "invalid configuration:\n{}", st.error().message);
      return exit_code::kUsage;
    }
    if (rc != CallbackReturn::Success) return fail("on_configure", rc);
    node->state_ = State::Inactive;
    Runner runner(*node, opt.heartbeat_hz);
    if (auto st = runner.start_heartbeat(); !st) {
      HRC_LOG_ERROR(log, "cannot publish heartbeats: {}", st.error().message);
      return exit_code::kDependencyUnavailable;
    }
    runner.publish(Clock::now(), true);  // so that a twin starting at the same moment sees this one too
    if (const std::string who = runner.wait_for_twin(twin_wait_s); !who.empty()) {
      if (!standby) {
        node->state_ = State::Error;
        node->report_error(runner.conflict_reason(who));
        return exit_code::kConflict;
      }
      if (const int sig = runner.stand_by(who, twin_wait_s, stop_signals)) {
        HRC_LOG_INFO(log, "stopping on {} (standby)", strsignal(sig));
        node->on_shutdown();
        node->state_ = State::Finalized;
        runner.publish(Clock::now(), true);
        return exit_code::kOk;
      }
    }
    if (const CallbackReturn r = node->on_activate(); r != CallbackReturn::Success) return fail("on_activate", r);
    HRC_LOG_INFO(log, "started on {} (domain {}, namespace '{}', profile {})", comm::to_string(dds.vendor),
                 dds.domain_id, dds.ns, dds.profile);

    const auto tick = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / std::max(node->tick_hz_, 0.1)));
    int signal_taken = 0;
    while (signal_taken == 0) {
      const timespec ts{static_cast<time_t>(tick.count() / 1'000'000'000), static_cast<long>(tick.count() % 1'000'000'000)};
      const int s = sigtimedwait(&stop_signals, nullptr, &ts);
      if (s > 0) {
        signal_taken = s;
        break;
      }
      runner.update_state();
      const State st = node->state();
      if (st == State::Active || st == State::Degraded) node->on_tick();
      if (const std::string who = runner.older_twin(Clock::now()); !who.empty())
        node->fail(runner.conflict_reason(who), ServiceNode::Failure::Conflict);
      if (node->failed()) break;
      runner.publish(Clock::now());
    }
    if (node->failed()) HRC_LOG_ERROR(log, "stopping on a fault: {}", node->counters().last_error);
    else HRC_LOG_INFO(log, "stopping on {}", strsignal(signal_taken));
    node->on_deactivate();
    node->on_shutdown();
    node->state_ = node->failed() ? State::Error : State::Finalized;
    runner.publish(Clock::now(), true);
    return node->failure_exit_code();
  } catch (const std::exception& e) {
    node->state_ = State::Error;
    HRC_LOG_ERROR(log, "fatal: {}", e.what());
    return exit_code::kRuntimeFailure;
  }
}

}  // namespace hrc::service
