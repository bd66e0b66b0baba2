// hrc-launch end to end with a real DDS service: SIGKILL the service through the launcher (fault
// injection), the watcher reports its writer lost within the lease, the launcher restarts it (policy
// on-failure), and the restarted service is matched again and heartbeats with a new seq.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "child_process.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/bench.hpp"
#include "hrc_idl/system.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

TEST(LaunchRestart, KilledServiceIsDetectedRestartedAndMatchedAgain) {
  const int domain = hrc::testing::unique_domain_id(91);
  const std::string dir = ::testing::TempDir() + "hrc_launch_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string deployment = dir + "/cell.yaml", state = dir + "/state.json";
  std::ofstream(deployment) << "name: restart-test\n"
                            << "dds: cyclonedds\n"
                            << "domain_id: " << domain << "\n"
                            << "services:\n"
                            << "  - name: example\n"
                            << "    executable: " << HRC_EXAMPLE_SERVICE << "\n"
                            << "    dds: fastdds\n"
                            << "    restart: on-failure\n"
                            << "    backoff_initial_ms: 100\n";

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

}  // namespace
