// A cell in containers (compose/, `hrc-launch --runtime podman`), end to end: build (or find) the
// runtime image, start hrc-mocap in one container on Fast DDS and hrc-collaboration in another on
// Cyclone DDS (localhost profiles, --network=host, a unique domain and namespace), and check from the
// host that both heartbeat as running and that collaboration counts mocap frames across the container
// boundary; then `podman kill` the mocap container and check that the launcher restarts it (policy
// on-failure) and that a SIGTERM of the launcher stops both containers and leaves none behind.
//
// Needs root and podman (tools/install-deps). Without them the test fails, unless HRC_SKIP_CONTAINERS=1.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "child_process.hpp"
#include "scratch_dir.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/comm/wait.hpp"
#include "hrc_idl/system.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;
using hrc_system::msg::ServiceState;

const std::string kImage = "localhost/hrc-runtime:ctest";

std::optional<std::string> find_in_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= p.size();) {
    auto end = std::min(p.find(':', start), p.size());
    auto candidate = p.substr(start, end - start) + "/" + exe;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return std::nullopt;
}

/// Runs a command to the end (bounded); returns its exit status and its stdout.
std::pair<int, std::string> run(std::vector<std::string> argv, std::chrono::milliseconds timeout) {
  ChildProcess p(std::move(argv));
  auto rc = p.wait(timeout);
  while (p.read_line(100ms)) {
  }
  if (!rc) {
    p.kill(SIGKILL);
    rc = p.wait(5s);
    return {-1, p.transcript()};
  }
  return {*rc, p.transcript()};
}

/// What the host sees of one service: its last heartbeat and health.
struct Seen {
  hrc::comm::Guid writer{};  ///< DDS writer of the heartbeats (service ids are stable across restarts)
  ServiceState state{ServiceState::SERVICE_UNKNOWN};
  std::uint64_t seq{0};
  std::uint64_t samples_in{0};
  int instances{0};  ///< distinct heartbeat writers (a restarted service has a new one)
};

bool running(ServiceState s) {  // as tools/demo: ACTIVE, or INACTIVE while waiting for inputs, or DEGRADED
  return s == ServiceState::SERVICE_ACTIVE || s == ServiceState::SERVICE_INACTIVE ||
         s == ServiceState::SERVICE_DEGRADED;
}

TEST(Containers, MixedVendorCellInContainersTalksAcrossContainersAndRestarts) {
  if (const char* skip = std::getenv("HRC_SKIP_CONTAINERS"); skip && std::string(skip) == "1")
    GTEST_SKIP() << "HRC_SKIP_CONTAINERS=1";
  ASSERT_EQ(::geteuid(), 0U) << "the container test needs root (podman runs as root here); "
                                "run it as root or set HRC_SKIP_CONTAINERS=1 to skip it";
  const auto podman = find_in_path("podman");
  ASSERT_TRUE(podman && find_in_path("runc") && find_in_path("debootstrap"))
      << "podman, runc and debootstrap are needed (install them with tools/install-deps), "
         "or set HRC_SKIP_CONTAINERS=1 to skip this test";
  const std::vector<std::string> P{*podman, "--runtime", "runc", "--cgroup-manager", "cgroupfs"};
  auto podman_cmd = [&P](std::vector<std::string> args) {
    auto a = P;
    a.insert(a.end(), args.begin(), args.end());
    return a;
  };

  // 1. The images: the base is cached by the hash of compose/base-packages.txt (debootstrap only on a
  //    fresh machine); the runtime layer adds this build's executables.
  const auto t0 = hrc::testing::monotonic_ns();
  auto [build_rc, build_out] = run({"/bin/bash", std::string(HRC_SOURCE_DIR) + "/compose/build-images", "--bin-dir",
                                    HRC_BIN_DIR, "--tag", kImage},
                                   540s);
  ASSERT_EQ(build_rc, 0) << "compose/build-images failed:\n" << build_out;
  std::printf("%simages ready in %.1f s\n", build_out.c_str(),
              static_cast<double>(hrc::testing::monotonic_ns() - t0) / 1e9);

  // 2. The cell: the same deployment format as on processes, with a unique domain and namespace.
  const int domain = hrc::testing::unique_domain_id(57);
  const std::string ns = "ctest" + std::to_string(::getpid());
  const hrc::testing::ScratchDir dir("containers");
  const std::string deployment = dir.file("cell.yaml"), state = dir.file("state.json");
  std::ofstream(deployment) << "name: containers-test\n"
                            << "dds: cyclonedds\n"
                            << "domain_id: " << domain << "\n"
                            << "namespace: " << ns << "\n"
                            << "profile: localhost\n"
                            << "services:\n"
                            << "  - name: mocap\n"
                            << "    executable: hrc-mocap\n"
                            << "    config: " << HRC_SOURCE_DIR << "/services/mocap/config/default.yaml\n"
                            << "    dds: fastdds\n"
                            << "    restart: on-failure\n"
                            << "    backoff_initial_ms: 100\n"
                            << "  - name: collaboration\n"
                            << "    executable: hrc-collaboration\n"
                            << "    restart: on-failure\n"
                            << "    backoff_initial_ms: 100\n";

  // The host watches with its own participant (Cyclone DDS), outside both containers.
  auto cfg = hrc::comm::config_from_environment().value();
  cfg.domain_id = domain;
  cfg.ns = ns;
  cfg.profile = "localhost";
  cfg.vendor = hrc::comm::Vendor::CycloneDds;
  auto part = hrc::comm::Participant::create(cfg).value();
  std::mutex m;
  std::map<std::string, Seen> seen;
  auto hb = part->create_subscriber<hrc_system::msg::Heartbeat>(
                    "system/heartbeat", hrc::comm::qos::state_latched(),
                    [&](const hrc_system::msg::Heartbeat& h, const hrc::comm::SampleInfo& info) {
                      std::lock_guard<std::mutex> g(m);
                      auto& s = seen[h.name];
                      if (s.instances == 0 || s.writer != info.publication) ++s.instances;
                      s.writer = info.publication;
                      s.state = h.state;
                      s.seq = h.seq;
                    })
                .value();
  auto health = part->create_subscriber<hrc_system::msg::Health>(
                        "system/health", hrc::comm::qos::state_latched(),
                        [&](const hrc_system::msg::Health& h, const hrc::comm::SampleInfo&) {
                          std::lock_guard<std::mutex> g(m);
                          seen[h.name].samples_in = h.samples_in;
                        })
                    .value();
  auto snapshot = [&](const std::string& name) {
    std::lock_guard<std::mutex> g(m);
    return seen[name];
  };

  const std::string prefix = "hrc-d" + std::to_string(domain) + "-" + ns;
  const std::string mocap_ctr = prefix + "-mocap", collab_ctr = prefix + "-collaboration";
  struct RemoveContainers {  // whatever happens below, no container of this test outlives it
    std::vector<std::string> argv;
    ~RemoveContainers() { run(argv, 30s); }
  } remove_containers{podman_cmd({"rm", "--force", "--ignore", "--time", "0", mocap_ctr, collab_ctr})};
  ChildProcess launcher({HRC_LAUNCH, deployment, "--runtime", "podman", "--image", kImage, "--state-file", state,
                         "--no-color", "--grace-ms", "10000"});
  // The launcher's output is read all along (a full pipe would stall it); conditions look at the transcript.
  auto pump = [&launcher] {
    while (launcher.read_line(10ms)) {  // (read_line truncates to whole ms: 1ms would never poll)
    }
  };
  auto logged = [&](const std::string& text, std::size_t from) {
    pump();
    return launcher.transcript().find(text, from) != std::string::npos;
  };
  ASSERT_TRUE(hrc::comm::wait_until([&] { return logged("[launch] started collaboration", 0); }, 30s))
      << launcher.transcript();

  // 3. Both heartbeat as running, seen from the host, and collaboration counts mocap's frames.
  ASSERT_TRUE(hrc::comm::wait_until(
      [&] { pump(); return running(snapshot("mocap").state) && running(snapshot("collaboration").state); }, 60s))
      << launcher.transcript();
  const auto frames0 = snapshot("collaboration").samples_in;
  ASSERT_TRUE(hrc::comm::wait_until([&] { pump(); return snapshot("collaboration").samples_in >= frames0 + 90; }, 30s))
      << "collaboration (Cyclone DDS, container " << collab_ctr << ") does not receive mocap frames (Fast DDS, "
      << mocap_ctr << "): samples_in stays at " << snapshot("collaboration").samples_in << "\n"
      << launcher.transcript();
  std::printf("collaboration received %llu frames so far\n",
              static_cast<unsigned long long>(snapshot("collaboration").samples_in));
  auto [ps_rc, ps_out] = run(podman_cmd({"ps", "--filter", "label=org.hrc.deployment=containers-test", "--format",
                                         "{{.Names}}"}),
                             30s);
  EXPECT_EQ(ps_rc, 0);
  EXPECT_NE(ps_out.find(mocap_ctr), std::string::npos) << ps_out;
  EXPECT_NE(ps_out.find(collab_ctr), std::string::npos) << ps_out;

  // 3b. A second launcher of the same cell is refused and does not replace the running containers.
  {
    // Through sh for its stderr (ChildProcess reads stdout only).
    auto [rc2, out2] = run({"/bin/sh", "-c", "exec \"$0\" \"$@\" 2>&1", HRC_LAUNCH, deployment, "--runtime", "podman",
                            "--image", kImage, "--state-file", state + ".second", "--no-color"},
                           30s);
    EXPECT_EQ(rc2, 2) << out2;
    EXPECT_NE(out2.find("is already run by another hrc-launch (pid " + std::to_string(launcher.pid())),
              std::string::npos)
        << out2;
    const auto frames_b = snapshot("collaboration").samples_in;
    EXPECT_TRUE(hrc::comm::wait_until([&] { pump(); return snapshot("collaboration").samples_in >= frames_b + 30; }, 20s))
        << "the first cell stopped after a second launcher was refused\n" << launcher.transcript();
    EXPECT_EQ(launcher.transcript().find("exited with code"), std::string::npos) << launcher.transcript();
  }

  // 4. podman kill the mocap container: the launcher sees `podman run` exit 137 and restarts it; the
  //    restarted mocap (a new service id) heartbeats and collaboration receives its frames again.
  const int instances = snapshot("mocap").instances;
  pump();
  const auto mark = launcher.transcript().size();
  auto [kill_rc, kill_out] = run(podman_cmd({"kill", mocap_ctr}), 30s);
  ASSERT_EQ(kill_rc, 0) << kill_out;
  ASSERT_TRUE(hrc::comm::wait_until([&] { return logged("[launch] mocap exited with code 137", mark); }, 20s))
      << launcher.transcript();
  ASSERT_TRUE(hrc::comm::wait_until([&] { return logged("[launch] started mocap", mark); }, 20s))
      << launcher.transcript();
  ASSERT_TRUE(hrc::comm::wait_until(
      [&] { pump(); auto s = snapshot("mocap"); return s.instances > instances && running(s.state); }, 60s))
      << launcher.transcript();
  const auto frames1 = snapshot("collaboration").samples_in;
  EXPECT_TRUE(hrc::comm::wait_until([&] { pump(); return snapshot("collaboration").samples_in >= frames1 + 90; }, 30s))
      << launcher.transcript();

  // 5. SIGTERM stops both (reverse order) and no container is left.
  launcher.kill(SIGTERM);
  EXPECT_EQ(launcher.wait(40s), 0) << launcher.transcript();
  while (launcher.read_line(100ms)) {
  }
  const auto& t = launcher.transcript();
  auto stop_collab = t.find("[launch] stopping collaboration"), stop_mocap = t.find("[launch] stopping mocap");
  EXPECT_TRUE(stop_collab != std::string::npos && stop_mocap != std::string::npos && stop_collab < stop_mocap) << t;
  auto [left_rc, left] = run(podman_cmd({"ps", "--all", "--filter", "label=org.hrc.deployment=containers-test",
                                         "--format", "{{.Names}}"}),
                             30s);
  EXPECT_EQ(left_rc, 0);
  EXPECT_EQ(left, "") << "containers left running after the launcher stopped";
}

}  // namespace
