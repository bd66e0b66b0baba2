// The service base, driven as a real process: options, configuration errors, readiness, heartbeats,
// and a clean stop on SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <mutex>

#include "child_process.hpp"
#include "scratch_dir.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/bench.hpp"
#include "hrc_idl/system.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;
using hrc_system::msg::Heartbeat;
using hrc_system::msg::ServiceState;

std::vector<std::string> env(int domain) {
  return {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_LOG_FORMAT=json", "HRC_DDS=cyclonedds"};
}

TEST(ServiceRun, HelpExitsZero) {
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--help"});
  EXPECT_TRUE(p.wait_for_line("usage:", 10s));
  EXPECT_EQ(p.wait(10s), 0);
}

TEST(ServiceRun, UnknownOptionIsUsageError) {
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--bogus"});
  EXPECT_EQ(p.wait(10s), hrc::service::exit_code::kUsage);
}

TEST(ServiceRun, BadVendorIsUsageError) {
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--dds", "opendds"}, env(hrc::testing::unique_domain_id(1)));
  EXPECT_EQ(p.wait(10s), hrc::service::exit_code::kUsage);
  EXPECT_NE(p.transcript().find("not one of: fastdds, cyclonedds"), std::string::npos) << p.transcript();
}

TEST(ServiceRun, OutOfRangeSettingNamesFileAndField) {
  const hrc::testing::ScratchDir dir("service_config");
  const auto cfg = dir.file("example.yaml");
  std::ofstream(cfg) << "example:\n  payload_bytes: 99999\n";
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--config", cfg}, env(hrc::testing::unique_domain_id(2)));
  EXPECT_EQ(p.wait(10s), hrc::service::exit_code::kUsage);
  EXPECT_NE(p.transcript().find(cfg + ": example.payload_bytes is 99999, allowed range 0..4096"), std::string::npos)
      << p.transcript();
}

TEST(ServiceRun, UnknownSettingIsRejected) {
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--set", "example.payload_byte=3"}, env(hrc::testing::unique_domain_id(3)));
  EXPECT_EQ(p.wait(10s), hrc::service::exit_code::kUsage);
  EXPECT_NE(p.transcript().find("example.payload_byte is not a known setting"), std::string::npos) << p.transcript();
}

TEST(ServiceRun, FailedActivationIsRuntimeFailure) {
  ChildProcess p({HRC_EXAMPLE_SERVICE, "--set", "example.fail_activate=true"}, env(hrc::testing::unique_domain_id(4)));
  EXPECT_EQ(p.wait(15s), hrc::service::exit_code::kRuntimeFailure);
}

/// The heartbeats of a test's domain, as a monitor sees them.
class HeartbeatWatch {
 public:
  explicit HeartbeatWatch(int domain, hrc::comm::Vendor vendor = hrc::comm::Vendor::CycloneDds) {
    auto cfg = hrc::comm::config_from_environment().value();
    cfg.domain_id = domain;
    cfg.vendor = vendor;
    part_ = hrc::comm::Participant::create(cfg).value();
    sub_.emplace(part_->create_subscriber<Heartbeat>("system/heartbeat", hrc::comm::qos::state_latched(),
        [this](const Heartbeat& h, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m_);
          beats_.push_back(h);
        }).value());
  }
  hrc::comm::Participant& participant() { return *part_; }
  /// The last heartbeat received (a default one, state UNKNOWN, before any).
  Heartbeat last() const {
    std::lock_guard<std::mutex> lock(m_);
    return beats_.empty() ? Heartbeat{} : beats_.back();
  }
  std::uint64_t first_seq() const {
    std::lock_guard<std::mutex> lock(m_);
    return beats_.empty() ? 0 : beats_.front().seq;
  }
  bool wait_state(ServiceState s, std::chrono::milliseconds timeout) const {
    return hrc::comm::wait_until([&] { return last().state == s; }, timeout);
  }

 private:
  std::shared_ptr<hrc::comm::Participant> part_;
  mutable std::mutex m_;
  std::vector<Heartbeat> beats_;
  std::optional<hrc::comm::Subscriber<Heartbeat>> sub_;
};

/// Reads a child's output until it exits or `timeout` passes; its exit status if it exited.
std::optional<int> run_out(ChildProcess& p, std::chrono::milliseconds timeout) {
  for (const auto until = std::chrono::steady_clock::now() + timeout; !p.wait(0ms) && std::chrono::steady_clock::now() < until;)
    p.read_line(100ms);
  while (p.wait(0ms) && p.read_line(100ms)) {
  }
  return p.wait(0ms);
}

/// The example service with these arguments and its log (stderr too).
ChildProcess logged_example(const std::string& args, const std::string& vendor, int domain) {
  auto e = env(domain);
  e.back() = "HRC_DDS=" + vendor;
  return ChildProcess({"/bin/sh", "-c", std::string("exec ") + HRC_EXAMPLE_SERVICE + " " + args + " 2>&1"}, e);
}

TEST(ServiceRun, ReadyOnlyWhenMatchedHeartbeatsAndCleanStop) {
  const int domain = hrc::testing::unique_domain_id(5);
  HeartbeatWatch watch(domain, hrc::comm::Vendor::FastDds);  // watch a Cyclone service from Fast DDS
  std::mutex hm;
  std::vector<hrc_system::msg::Health> health;
  auto health_sub = watch.participant().create_subscriber<hrc_system::msg::Health>(
      "system/health", hrc::comm::qos::state_latched(), [&](const hrc_system::msg::Health& h, const hrc::comm::SampleInfo&) {
        std::lock_guard<std::mutex> lock(hm);
        health.push_back(h);
      }).value();
  ChildProcess svc({HRC_EXAMPLE_SERVICE, "--heartbeat-hz", "20", "--name", "example_1"}, env(domain));
  ASSERT_TRUE(watch.wait_state(ServiceState::SERVICE_INACTIVE, 15s))
      << "no INACTIVE heartbeat while nobody reads example/count\n" << svc.transcript();
  EXPECT_TRUE(hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(hm);
    return !health.empty() && health.back().waiting_for == "a reader on example/count";
  }, 5s)) << "its health says what it waits for";
  std::atomic<int> counted{0};
  auto reader = watch.participant().create_subscriber<hrc_bench::msg::Blob>("example/count", hrc::comm::qos::event(),
      [&](const hrc_bench::msg::Blob&, const hrc::comm::SampleInfo&) { ++counted; }).value();
  ASSERT_TRUE(watch.wait_state(ServiceState::SERVICE_ACTIVE, 15s)) << svc.transcript();
  EXPECT_TRUE(hrc::comm::wait_until([&] { return counted > 3; }, 10s));
  EXPECT_TRUE(hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(hm);
    return !health.empty() && health.back().state == ServiceState::SERVICE_ACTIVE && health.back().waiting_for.empty();
  }, 5s)) << "active, it waits for nothing";
  const Heartbeat last = watch.last();
  EXPECT_EQ(last.name, "example_1");
  const auto id = hrc::service::service_id("example_1");
  EXPECT_TRUE(std::equal(id.begin(), id.end(), last.service_id.begin()));
  EXPECT_GT(last.seq, watch.first_seq());
  EXPECT_EQ(last.pid, static_cast<std::uint32_t>(svc.pid()));
  EXPECT_NE(last.incarnation, 0u);
  EXPECT_GT(last.started_ns, 0);
  EXPECT_FALSE(last.host.empty());
  svc.kill(SIGTERM);
  EXPECT_EQ(svc.wait(15s), hrc::service::exit_code::kOk) << svc.transcript();
  EXPECT_TRUE(watch.wait_state(ServiceState::SERVICE_FINALIZED, 5s));
}

TEST(ServiceRun, AFaultStopsTheServiceWithRuntimeFailure) {
  // ServiceNode::fail: the service stops after that tick, says why, and its last heartbeat is ERROR.
  const int domain = hrc::testing::unique_domain_id(6);
  HeartbeatWatch watch(domain);
  auto reader = watch.participant().create_subscriber<hrc_bench::msg::Blob>("example/count", hrc::comm::qos::event(),
      [](const hrc_bench::msg::Blob&, const hrc::comm::SampleInfo&) {}).value();
  auto svc = logged_example("--set example.fail_at_count=5", "cyclonedds", domain);
  EXPECT_EQ(run_out(svc, 20s), hrc::service::exit_code::kRuntimeFailure) << svc.transcript();
  EXPECT_NE(svc.transcript().find("stopping on a fault: example fault at count 5"), std::string::npos) << svc.transcript();
  EXPECT_TRUE(watch.wait_state(ServiceState::SERVICE_ERROR, 5s)) << "the last heartbeat says ERROR";
}

TEST(ServiceRun, ASecondProcessUnderTheSameNameStopsBeforeItStartsWork) {
  // A service started again while it still runs (here on the other DDS vendor): the new process
  // exits 4 (exit_code::kConflict) naming the running one, which goes on.
  const int domain = hrc::testing::unique_domain_id(7);
  HeartbeatWatch watch(domain);
  auto first = logged_example("--heartbeat-hz 10 --name twin_1", "cyclonedds", domain);
  ASSERT_TRUE(hrc::comm::wait_until([&] { return watch.last().pid == static_cast<std::uint32_t>(first.pid()); }, 15s))
      << first.transcript();

  // It looks for a twin for 5 s before it works: discovery across vendors on a loaded machine
  // (the whole suite running) can take over 1 s, the default.
  auto second = logged_example("--heartbeat-hz 10 --name twin_1 --set service.twin_wait_s=5", "fastdds", domain);
  EXPECT_EQ(run_out(second, 15s), hrc::service::exit_code::kConflict) << second.transcript();
  EXPECT_NE(second.transcript().find("another process runs as service 'twin_1' in domain " + std::to_string(domain) +
                                     ", namespace 'hrc' (pid " + std::to_string(first.pid()) + " on host "),
            std::string::npos) << second.transcript();
  EXPECT_NE(second.transcript().find("this one, started later, stops; stop one of them, or give this one another --name"),
            std::string::npos) << second.transcript();
  EXPECT_EQ(second.transcript().find("started on"), std::string::npos) << "it never started work\n" << second.transcript();

  const std::uint64_t seq = watch.last().seq;
  EXPECT_TRUE(hrc::comm::wait_until([&] {
    const Heartbeat b = watch.last();
    return b.seq > seq + 3 && b.pid == static_cast<std::uint32_t>(first.pid());
  }, 5s)) << "the first one goes on";
  EXPECT_FALSE(first.wait(0ms)) << first.transcript();
}

TEST(ServiceRun, OfTwoProcessesStartedTogetherUnderOneNameExactlyOneRuns) {
  // Each announces itself before it looks for a twin, so the one started later stops before it
  // works; if discovery is slower than that, at the first heartbeat after.
  const int domain = hrc::testing::unique_domain_id(8);
  auto a = logged_example("--heartbeat-hz 10 --name twin_2", "cyclonedds", domain);
  auto b = logged_example("--heartbeat-hz 10 --name twin_2", "cyclonedds", domain);
  std::optional<int> sa, sb;
  for (const auto until = std::chrono::steady_clock::now() + 15s; !sa && !sb && std::chrono::steady_clock::now() < until;) {
    a.read_line(50ms);
    b.read_line(50ms);
    sa = a.wait(0ms);
    sb = b.wait(0ms);
  }
  ASSERT_TRUE(sa || sb) << "neither stopped\n" << a.transcript() << "\n" << b.transcript();
  EXPECT_EQ(sa.value_or(sb.value_or(0)), hrc::service::exit_code::kConflict);
  // The other one keeps running (checked for two more seconds).
  ChildProcess& survivor = sa ? b : a;
  for (const auto until = std::chrono::steady_clock::now() + 2s; std::chrono::steady_clock::now() < until;) survivor.read_line(50ms);
  EXPECT_FALSE(survivor.wait(0ms)) << survivor.transcript();
}

TEST(ServiceRun, AStandbyTakesOverWhenTheRunningProcessEnds) {
  // With service.standby the second process waits as STANDBY (no work) instead of stopping. A
  // clean stop of the first hands over as soon as the standby has looked for others for
  // twin_wait_s (the first's last heartbeat says FINALIZED); a crash (SIGKILL) once the crashed
  // one's heartbeat writer is lost. A third process stands by for the second (the older standby),
  // and a standby stops cleanly on SIGTERM.
  const int domain = hrc::testing::unique_domain_id(9);
  HeartbeatWatch watch(domain);
  auto first = logged_example("--heartbeat-hz 10 --name standby_1", "cyclonedds", domain);
  ASSERT_TRUE(hrc::comm::wait_until([&] { return watch.last().pid == static_cast<std::uint32_t>(first.pid()); }, 15s))
      << first.transcript();
  const auto stand_by = [](ChildProcess& p) {
    return p.wait_for_text("standby: service 'standby_1' runs as pid ", 15s).has_value();
  };
  const auto takes_over = [](ChildProcess& p, std::chrono::seconds timeout) {
    return p.wait_for_text("started on", timeout).has_value();
  };
  auto second = logged_example("--heartbeat-hz 10 --name standby_1 --set service.twin_wait_s=5 --set service.standby=true",
                               "fastdds", domain);
  ASSERT_TRUE(stand_by(second)) << second.transcript();
  EXPECT_NE(second.transcript().find("runs as pid " + std::to_string(first.pid()) + " on host "), std::string::npos)
      << second.transcript();
  EXPECT_TRUE(hrc::comm::wait_until([&] {
    const Heartbeat b = watch.last();
    return b.pid == static_cast<std::uint32_t>(second.pid()) && b.state == ServiceState::SERVICE_STANDBY;
  }, 5s)) << "its heartbeats say STANDBY";
  EXPECT_EQ(second.transcript().find("started on"), std::string::npos) << second.transcript();

  auto third = logged_example("--heartbeat-hz 10 --name standby_1 --set service.twin_wait_s=5 --set service.standby=true",
                              "cyclonedds", domain);
  ASSERT_TRUE(stand_by(third)) << third.transcript();

  // A clean stop: the second (the older standby) takes over, the third waits on.
  first.kill(SIGTERM);
  EXPECT_EQ(run_out(first, 10s), 0) << first.transcript();
  const auto stopped = std::chrono::steady_clock::now();
  ASSERT_TRUE(takes_over(second, 10s)) << second.transcript();
  std::printf("standby took over %.2f s after a clean stop\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped).count());
  EXPECT_NE(second.transcript().find("taking over as service 'standby_1' after "), std::string::npos) << second.transcript();

  // A crash: the third takes over once the second's heartbeat writer is lost (500 ms lease), not
  // 3 s later when its heartbeats would be stale.
  second.kill(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(takes_over(third, 15s)) << third.transcript();
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  std::printf("standby took over %.2f s after a crash\n", after_s);
  EXPECT_LT(after_s, 2.5) << "the lost writer ended it, not the 3 s freshness";
  EXPECT_EQ(third.transcript().find("started on"), third.transcript().rfind("started on")) << "it started work once";

  // A standby that is stopped stops cleanly.
  auto fourth = logged_example("--heartbeat-hz 10 --name standby_1 --set service.twin_wait_s=5 --set service.standby=true",
                               "cyclonedds", domain);
  ASSERT_TRUE(stand_by(fourth)) << fourth.transcript();
  fourth.kill(SIGTERM);
  EXPECT_EQ(run_out(fourth, 10s), 0) << fourth.transcript();
  EXPECT_NE(fourth.transcript().find("stopping on Terminated (standby)"), std::string::npos) << fourth.transcript();
  EXPECT_FALSE(third.wait(0ms)) << third.transcript();
}

TEST(ServiceId, StableAndDistinct) {
  EXPECT_EQ(hrc::service::service_id("mocap"), hrc::service::service_id("mocap"));
  EXPECT_NE(hrc::service::service_id("mocap"), hrc::service::service_id("vision"));
}

}  // namespace
