// Several machines, simulated: two network namespaces made by the test, joined by a veth pair, each with
// only lo and its veth end up (addresses inside the namespaces only). Every vendor pair uses the multihost
// profile (unicast to HRC_DDS_PEERS, no multicast) and must deliver a transient-local history and keyed
// state across the "hosts", and report a SIGKILLed writer on the other host as lost; a service
// started on the second host under the name of one running on the first stops, a launcher's
// standby there takes over when the first one is killed, and a hot standby that took over during a
// partition stops when the partition heals.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "child_process.hpp"
#include "netns_pair.hpp"
#include "scratch_dir.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

struct Pair {
  std::string pub, sub;
};

class MultiHost : public ::testing::TestWithParam<Pair> {
 protected:
  void SetUp() override {
    std::string why;
    hosts_ = hrc::testing::NetnsPair::create(why);
    if (!hosts_ && why.rfind("needs root", 0) == 0) GTEST_SKIP() << why;
    ASSERT_NE(hosts_, nullptr) << why;
    a_ = hosts_->a();
    b_ = hosts_->b();
    ip_a_ = hosts_->ip_a();
    ip_b_ = hosts_->ip_b();
  }
  std::vector<std::string> host(const std::string& ns, const std::string& role) const {
    return {"/usr/sbin/ip", "netns", "exec", ns, HRC_INTEROP_PEER, role};
  }
  std::vector<std::string> env(const std::string& vendor, const std::string& self, const std::string& peer) const {
    return {"HRC_DDS=" + vendor, "HRC_DDS_PROFILE=multihost", "HRC_DDS_SELF_IP=" + self, "HRC_DDS_PEERS=" + peer,
            "HRC_DOMAIN_ID=7"};
  }
  std::unique_ptr<hrc::testing::NetnsPair> hosts_;
  std::string a_, b_, ip_a_, ip_b_;
};

TEST_P(MultiHost, LateJoinerOnAnotherHostGetsHistoryAndKeyedState) {
  const auto& [pv, sv] = GetParam();
  ChildProcess pub(host(a_, "latched-pub"), env(pv, ip_a_, ip_b_));
  ASSERT_TRUE(pub.wait_for_line("PUBLISHED", 20s)) << pub.transcript();
  ChildProcess sub(host(b_, "latched-sub"), env(sv, ip_b_, ip_a_));
  auto latched = sub.wait_for_line("LATCHED", 30s);
  ASSERT_TRUE(latched) << sub.transcript();
  EXPECT_EQ(*latched, "LATCHED 16 17 18 19 20");
  auto keyed = sub.wait_for_line("KEYED", 5s);
  ASSERT_TRUE(keyed);
  EXPECT_EQ(*keyed, "KEYED 1:4 2:4 3:4");
}

TEST_P(MultiHost, KilledWriterOnAnotherHostIsReportedLost) {
  const auto& [pv, sv] = GetParam();
  ChildProcess sub(host(b_, "watch-sub"), env(sv, ip_b_, ip_a_));
  ChildProcess pub(host(a_, "alive-pub"), env(pv, ip_a_, ip_b_));
  ASSERT_TRUE(pub.wait_for_line("STARTED", 20s)) << pub.transcript();
  ASSERT_TRUE(sub.wait_for_line("RECEIVING", 10s)) << sub.transcript();
  const auto killed = hrc::testing::monotonic_ns();
  // `ip netns exec` execs the peer, so the child's pid is the peer's.
  pub.kill(SIGKILL);
  auto lost = sub.wait_for_line("LOST", 10s);
  ASSERT_TRUE(lost) << sub.transcript();
  const double ms = static_cast<double>(std::stoll(lost->substr(5)) - killed) / 1e6;
  std::printf("multihost kill-detection %s->%s: %.1f ms\n", pv.c_str(), sv.c_str(), ms);
  EXPECT_LE(ms, 900.0);  // lease 500 ms + margin, as in the single-host test
}

TEST_P(MultiHost, TheSameServiceStartedOnASecondHostStops) {
  // A service that runs on host a is started on host b too (a second machine set up alike): the
  // one on b exits 4 (a conflict) before it starts work, naming the one on a, which goes on.
  const auto& [av, bv] = GetParam();
  const auto service = [&](const std::string& ns, double twin_wait_s) {
    return std::vector<std::string>{"/usr/sbin/ip", "netns", "exec", ns, "/bin/sh", "-c",
                                    std::string("exec ") + HRC_EXAMPLE_SERVICE + " --name cell_svc --set service.twin_wait_s=" +
                                        std::to_string(twin_wait_s) + " 2>&1"};
  };
  ChildProcess first(service(a_, 1.0), env(av, ip_a_, ip_b_));
  std::optional<std::string> started;
  for (const auto until = std::chrono::steady_clock::now() + 20s; !started && std::chrono::steady_clock::now() < until;)
    if (auto l = first.read_line(1s); l && l->find("started on") != std::string::npos) started = l;
  ASSERT_TRUE(started) << first.transcript();

  // Discovery across the hosts (unicast to the peer) takes longer than on one: b looks for 8 s.
  ChildProcess second(service(b_, 8.0), env(bv, ip_b_, ip_a_));
  for (const auto until = std::chrono::steady_clock::now() + 20s; !second.wait(0ms) && std::chrono::steady_clock::now() < until;)
    second.read_line(100ms);
  while (second.wait(0ms) && second.read_line(100ms)) {
  }
  EXPECT_EQ(second.wait(0ms), 4) << "exit_code::kConflict\n" << second.transcript();
  EXPECT_NE(second.transcript().find("another process runs as service 'cell_svc' in domain 7, namespace 'hrc' (pid " +
                                     std::to_string(first.pid()) + " on host "),
            std::string::npos) << second.transcript();
  EXPECT_EQ(second.transcript().find("started on"), std::string::npos) << "it never started work\n" << second.transcript();
  EXPECT_FALSE(first.wait(0ms)) << first.transcript();
}

TEST_P(MultiHost, AStandbyOnASecondHostTakesOverWhenTheFirstIsKilled) {
  // Failover: host b runs the service under hrc-launch with restart: always. While host a's
  // process runs, b's exits 4 at each try and waits as a standby; a crash on host a (SIGKILL)
  // and b's next try starts work.
  const auto& [av, bv] = GetParam();
  ChildProcess first({"/usr/sbin/ip", "netns", "exec", a_, "/bin/sh", "-c",
                      std::string("exec ") + HRC_EXAMPLE_SERVICE + " --name cell_svc 2>&1"},
                     env(av, ip_a_, ip_b_));
  ASSERT_TRUE(first.wait_for_text("started on", 20s)) << first.transcript();

  const hrc::testing::ScratchDir dir("multihost_standby");
  const std::string deployment = dir.file("cell.yaml");
  // Discovery across the hosts takes longer than on one: each try looks for the twin for 8 s.
  std::ofstream(deployment) << "name: standby-cell\ndds: " << bv << "\ndomain_id: 7\nprofile: multihost\nservices:\n"
                            << "  - name: cell_svc\n    executable: " << HRC_EXAMPLE_SERVICE << "\n"
                            << "    args: [--set, service.twin_wait_s=8]\n    restart: always\n    backoff_max_ms: 300\n";
  auto launcher_env = env(bv, ip_b_, ip_a_);
  launcher_env.erase(launcher_env.begin());  // the deployment names the vendor
  ChildProcess launcher({"/usr/sbin/ip", "netns", "exec", b_, HRC_LAUNCH, deployment, "--state-file", dir.file("state.json"),
                         "--no-color"},
                        launcher_env);
  ASSERT_TRUE(launcher.wait_for_text("standby, restart: always; trying again in 300 ms", 40s)) << launcher.transcript();
  EXPECT_NE(launcher.transcript().find("another process runs as service 'cell_svc' in domain 7"), std::string::npos)
      << launcher.transcript();

  const auto killed = std::chrono::steady_clock::now();
  first.kill(SIGKILL);
  ASSERT_TRUE(launcher.wait_for_text("started on", 40s)) << "the standby takes over\n" << launcher.transcript();
  std::printf("standby on host b (%s) took over %.1f s after host a's service (%s) was killed\n", bv.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count(), av.c_str());
  launcher.kill(SIGTERM);
  EXPECT_EQ(launcher.wait(20s), 0) << launcher.transcript();
}

TEST_P(MultiHost, AfterAPartitionHealsTheStandbyThatTookOverStops) {
  // Split brain, and how it ends: host b's hot standby (service.standby) takes over when the link
  // to host a goes down (a's heartbeats go stale), though a's service still runs. When the link is
  // back, the one started later (b's) finds the older one and stops with exit 4; a's goes on.
  const auto& [av, bv] = GetParam();
  const auto service = [&](const std::string& ns, const std::string& sets) {
    return std::vector<std::string>{"/usr/sbin/ip", "netns", "exec", ns, "/bin/sh", "-c",
                                    std::string("exec ") + HRC_EXAMPLE_SERVICE + " --name cell_svc --heartbeat-hz 10 " +
                                        sets + " 2>&1"};
  };
  ChildProcess first(service(a_, ""), env(av, ip_a_, ip_b_));
  ASSERT_TRUE(first.wait_for_text("started on", 20s)) << first.transcript();
  ChildProcess second(service(b_, "--set service.twin_wait_s=8 --set service.standby=true"), env(bv, ip_b_, ip_a_));
  ASSERT_TRUE(second.wait_for_text("standby: service 'cell_svc' runs as pid " + std::to_string(first.pid()), 20s))
      << second.transcript();

  ASSERT_TRUE(hosts_->set_link(false));
  const auto cut = std::chrono::steady_clock::now();
  const bool took_over = second.wait_for_text("started on", 30s).has_value();
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - cut).count();
  if (!took_over) (void)hosts_->set_link(true);
  ASSERT_TRUE(took_over) << second.transcript();
  std::printf("partition: the standby on b (%s) took over %.1f s after the link went down\n", bv.c_str(), after_s);

  ASSERT_TRUE(hosts_->set_link(true));
  const auto healed = std::chrono::steady_clock::now();
  for (const auto until = healed + 40s; !second.wait(0ms) && std::chrono::steady_clock::now() < until;)
    second.read_line(200ms);
  while (second.wait(0ms) && second.read_line(100ms)) {
  }
  ASSERT_TRUE(second.wait(0ms)) << "both still act as the service after the link is back\n" << second.transcript();
  std::printf("partition healed: b's stopped %.1f s after the link was back\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - healed).count());
  EXPECT_EQ(second.wait(0ms), 4) << "exit_code::kConflict\n" << second.transcript();
  EXPECT_NE(second.transcript().find("another process runs as service 'cell_svc' in domain 7, namespace 'hrc' (pid " +
                                     std::to_string(first.pid()) + " on host "),
            std::string::npos) << second.transcript();
  EXPECT_FALSE(first.wait(0ms)) << first.transcript();
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, MultiHost,
                         ::testing::Values(Pair{"fastdds", "cyclonedds"}, Pair{"cyclonedds", "fastdds"},
                                           Pair{"fastdds", "fastdds"}, Pair{"cyclonedds", "cyclonedds"}),
                         [](const auto& p) { return p.param.pub + "_to_" + p.param.sub; });

}  // namespace
