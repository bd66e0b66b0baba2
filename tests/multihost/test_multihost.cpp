// Several machines, simulated: two network namespaces made by the test, joined by a veth pair, each with
// only lo and its veth end up (addresses inside the namespaces only). Every vendor pair uses the multihost
// profile (unicast to HRC_DDS_PEERS, no multicast) and must deliver a transient-local history and keyed
// state across the "hosts", and report a SIGKILLed writer on the other host as lost.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "child_process.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

struct Pair {
  std::string pub, sub;
};

class MultiHost : public ::testing::TestWithParam<Pair> {
 protected:
  void SetUp() override {
    if (geteuid() != 0 || sh("ip netns list") != 0) GTEST_SKIP() << "needs root and iproute2 (ip netns)";
    const int id = static_cast<int>(getpid() % 200) + 20;
    const std::string suffix = std::to_string(getpid());
    a_ = "hrc_h1_" + suffix;
    b_ = "hrc_h2_" + suffix;
    ip_a_ = "10.77." + std::to_string(id) + ".1";
    ip_b_ = "10.77." + std::to_string(id) + ".2";
    const std::string va = "hv1_" + suffix, vb = "hv2_" + suffix;
    const std::string script =
        "set -e; ip netns add " + a_ + "; ip netns add " + b_ + ";" +
        "ip link add " + va + " type veth peer name " + vb + ";" +
        "ip link set " + va + " netns " + a_ + "; ip link set " + vb + " netns " + b_ + ";" +
        "ip -n " + a_ + " addr add " + ip_a_ + "/24 dev " + va + "; ip -n " + b_ + " addr add " + ip_b_ + "/24 dev " + vb + ";" +
        "ip -n " + a_ + " link set lo up; ip -n " + b_ + " link set lo up;" +
        "ip -n " + a_ + " link set " + va + " up; ip -n " + b_ + " link set " + vb + " up";
    ASSERT_EQ(sh("bash -c '" + script + "'"), 0) << "could not create the test namespaces";
    created_ = true;
  }
  void TearDown() override {
    if (created_) {
      sh("ip netns del " + a_);
      sh("ip netns del " + b_);
    }
  }
  std::vector<std::string> host(const std::string& ns, const std::string& role) const {
    return {"/usr/sbin/ip", "netns", "exec", ns, HRC_INTEROP_PEER, role};
  }
  std::vector<std::string> env(const std::string& vendor, const std::string& self, const std::string& peer) const {
    return {"HRC_DDS=" + vendor, "HRC_DDS_PROFILE=multihost", "HRC_DDS_SELF_IP=" + self, "HRC_DDS_PEERS=" + peer,
            "HRC_DOMAIN_ID=7"};
  }
  std::string a_, b_, ip_a_, ip_b_;
  bool created_{false};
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

INSTANTIATE_TEST_SUITE_P(VendorPairs, MultiHost,
                         ::testing::Values(Pair{"fastdds", "cyclonedds"}, Pair{"cyclonedds", "fastdds"},
                                           Pair{"fastdds", "fastdds"}, Pair{"cyclonedds", "cyclonedds"}),
                         [](const auto& p) { return p.param.pub + "_to_" + p.param.sub; });

}  // namespace
