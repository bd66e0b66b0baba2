// hrc-launch end to end with a real DDS service: SIGKILL the service through the launcher (fault
// injection), the watcher reports its writer lost within the lease, the launcher restarts it (policy
// on-failure), and the restarted service is matched again and heartbeats with a new seq. A service
// whose name another process holds (exit 4) is not restarted under on-failure, and waits as a
// standby under always until the other one ends.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "child_process.hpp"
#include "scratch_dir.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/bench.hpp"
#include "hrc_idl/system.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

/// A deployment `<tag>.yaml` in `dir` of one example service in `domain`; `fields` are the service's
/// further lines ("    restart: always\n"). Returns the file's path.
std::string example_deployment(const hrc::testing::ScratchDir& dir, const std::string& tag, int domain,
                               const std::string& fields) {
  const std::string deployment = dir.file(tag + ".yaml");
  std::ofstream(deployment) << "name: " << tag << "\ndds: cyclonedds\ndomain_id: " << domain << "\nservices:\n"
                            << "  - name: example\n    executable: " << HRC_EXAMPLE_SERVICE << "\n" << fields;
  return deployment;
}

TEST(LaunchRestart, KilledServiceIsDetectedRestartedAndMatchedAgain) {
  const int domain = hrc::testing::unique_domain_id(91);
  const hrc::testing::ScratchDir dir("launch_restart");
  const std::string deployment = example_deployment(dir, "restart-test", domain,
                                                    "    dds: fastdds\n    restart: on-failure\n    backoff_initial_ms: 100\n");
  const std::string state = deployment + ".state.json";

  auto cfg = hrc::comm::config_from_environment().value();
  cfg.domain_id = domain;
  cfg.vendor = hrc::comm::Vendor::CycloneDds;  // a Cyclone watcher of a Fast DDS service
  auto part = hrc::comm::Participant::create(cfg).value();
  std::atomic<int> lost{0};
  std::atomic<std::int64_t> lost_at{0};
  std::mutex m;
  std::vector<std::uint64_t> seqs;
  std::vector<hrc::comm::Guid> writers;
  hrc::comm::SubscriberListener l;
  l.on_writer_lost = [&](const hrc::comm::LivelinessStatus&) {
    lost_at = hrc::testing::monotonic_ns();
    ++lost;
  };
  auto data = part->create_subscriber<hrc_bench::msg::Blob>("example/count", hrc::comm::qos::event(),
      [&](const hrc_bench::msg::Blob& b, const hrc::comm::SampleInfo& info) {
        std::lock_guard<std::mutex> lock(m);
        seqs.push_back(b.seq);
        writers.push_back(info.publication);
      }, l).value();

  ChildProcess launcher({HRC_LAUNCH, deployment, "--state-file", state, "--no-color"});
  ASSERT_TRUE(data.wait_for_matched(1, 20s)) << launcher.transcript();
  ASSERT_TRUE(hrc::comm::wait_until([&] { std::lock_guard<std::mutex> g(m); return seqs.size() > 3; }, 20s));

  const auto killed = hrc::testing::monotonic_ns();
  ChildProcess kill({HRC_LAUNCH, "--kill", "example", "--signal", "KILL", "--state-file", state});
  ASSERT_EQ(kill.wait(10s), 0) << kill.transcript();
  ASSERT_TRUE(hrc::comm::wait_until([&] { return lost.load() > 0; }, 5s));
  const double detect_ms = static_cast<double>(lost_at - killed) / 1e6;
  std::printf("launch kill-detection fastdds->cyclonedds: %.1f ms\n", detect_ms);
  EXPECT_LE(detect_ms, 900.0);

  // Restarted by the launcher: samples come from a new writer and the reader is matched again. (Not "its
  // counter starts at 1": the first samples of a new mixed-vendor match may be lost, DDS-INTEROP §2.)
  hrc::comm::Guid first_writer{};
  {
    std::lock_guard<std::mutex> g(m);
    first_writer = writers.front();
    seqs.clear();
    writers.clear();
  }
  EXPECT_TRUE(launcher.wait_for_line("[launch] example exited", 10s)) << launcher.transcript();
  ASSERT_TRUE(hrc::comm::wait_until(
      [&] {
        std::lock_guard<std::mutex> g(m);
        return !writers.empty() && writers.back() != first_writer && data.matched_count() >= 1;
      },
      20s))
      << launcher.transcript();
  launcher.kill(SIGTERM);
  EXPECT_EQ(launcher.wait(20s), 0) << launcher.transcript();
}

/// The example service under hrc-launch with `restart` (twin_wait_s 5: discovery on a loaded
/// machine can take over the default 1 s, and then the later process would start work before it
/// stops, with the same exit code).
std::string conflict_deployment(const hrc::testing::ScratchDir& dir, const std::string& tag, int domain,
                                const std::string& restart) {
  return example_deployment(dir, "conflict-" + tag, domain,
                            "    args: [--set, service.twin_wait_s=5]\n    restart: " + restart + "\n    backoff_max_ms: 300\n");
}

TEST(LaunchRestart, AServiceWhoseNameAnotherProcessHoldsIsNotRestartedOrWaitsAsAStandby) {
  const int domain = hrc::testing::unique_domain_id(92);
  const hrc::testing::ScratchDir dir("launch_conflict");
  // The process already running as service 'example' (started by hand, by another launcher, on
  // another machine).
  ChildProcess first({"/bin/sh", "-c", std::string("exec ") + HRC_EXAMPLE_SERVICE + " 2>&1"},
                     {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS=cyclonedds"});
  ASSERT_TRUE(first.wait_for_text("started on", 20s)) << first.transcript();

  // on-failure: exit 4, not restarted; the launcher ends with 1 and says why.
  {
    const std::string deployment = conflict_deployment(dir, "onfailure", domain, "on-failure");
    ChildProcess launcher({HRC_LAUNCH, deployment, "--state-file", deployment + ".state", "--no-color"});
    EXPECT_TRUE(launcher.wait_for_text("example exited with code 4 (signal none)", 30s)) << launcher.transcript();
    EXPECT_EQ(launcher.wait(10s), 1) << launcher.transcript();
    EXPECT_NE(launcher.transcript().find("another process runs as service 'example' in domain " + std::to_string(domain)),
              std::string::npos) << launcher.transcript();
    EXPECT_NE(launcher.transcript().find("not restarting (another process holds its role (exit 4); restarting cannot "
                                         "help while it runs; restart: on-failure)"),
              std::string::npos) << launcher.transcript();
    EXPECT_EQ(launcher.transcript().find("restart 1/"), std::string::npos) << launcher.transcript();
  }

  // always: a standby, tried again every backoff_max_ms; it takes the role once the first ends. Only
  // the first attempt's conflict is shown; later ones are summarised at attempts 2, 4, 8, ...
  const std::string deployment = conflict_deployment(dir, "always", domain, "always");
  ChildProcess launcher({HRC_LAUNCH, deployment, "--state-file", deployment + ".state", "--no-color"});
  ASSERT_TRUE(launcher.wait_for_text("standby, restart: always; trying again in 300 ms (further attempts are summarised)",
                                     30s)) << launcher.transcript();
  ASSERT_TRUE(launcher.wait_for_text("example still a standby after 4 attempts", 60s)) << launcher.transcript();
  const std::string standing_by = launcher.transcript();
  EXPECT_EQ(standing_by.find("another process runs as service 'example'"),
            standing_by.rfind("another process runs as service 'example'")) << "one conflict shown\n" << standing_by;
  EXPECT_EQ(standing_by.find("started example"), standing_by.rfind("started example")) << standing_by;
  EXPECT_EQ(standing_by.find("example still a standby after 3 attempts"), std::string::npos) << standing_by;
  EXPECT_EQ(standing_by.find("started on"), std::string::npos) << standing_by;
  first.kill(SIGTERM);
  ASSERT_EQ(first.wait(10s), 0) << first.transcript();
  EXPECT_TRUE(launcher.wait_for_text("started on", 30s)) << "the standby takes over\n" << launcher.transcript();
  EXPECT_NE(launcher.transcript().find("example holds its role now (it has run longer than the attempts that conflicted)"),
            std::string::npos) << launcher.transcript();
  EXPECT_EQ(launcher.transcript().find("giving up"), std::string::npos) << launcher.transcript();
  launcher.kill(SIGTERM);
  EXPECT_EQ(launcher.wait(20s), 0) << launcher.transcript();
}

}  // namespace
