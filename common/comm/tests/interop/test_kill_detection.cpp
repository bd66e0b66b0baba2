// Kill detection: SIGKILL a publishing process; the subscriber (every vendor pair) reports the writer
// lost within the liveliness lease plus a stated margin.
#include <gtest/gtest.h>
#include <signal.h>

#include <string>

#include "../support/child_process.hpp"
#include "hrc/comm/qos_profiles.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

struct Pair {
  std::string pub, sub;
};

// Margin over the lease: the lease is checked on a timer and the reader's thread must be scheduled on
// a loaded 2-core machine. DDS-INTEROP.md measured 450-500 ms for a 500 ms lease.
constexpr auto kMargin = 400ms;

class KillDetection : public ::testing::TestWithParam<Pair> {
 protected:
  std::vector<std::string> env(const std::string& vendor, int offset, std::vector<std::string> extra = {}) const {
    const auto& [pv, sv] = GetParam();
    const int domain = hrc::testing::unique_domain_id(static_cast<int>(pv.size() * 3 + sv.size() + offset));
    extra.push_back("HRC_DDS=" + vendor);
    extra.push_back("HRC_DOMAIN_ID=" + std::to_string(domain));
    return extra;
  }
  void expect_lost_in_time(ChildProcess& pub, ChildProcess& sub, const char* what);
};

TEST_P(KillDetection, WriterLostWithinLeasePlusMargin) {
  const auto& [pv, sv] = GetParam();
  ChildProcess sub({HRC_INTEROP_PEER, "watch-sub"}, env(sv, 50));
  ChildProcess pub({HRC_INTEROP_PEER, "alive-pub"}, env(pv, 50));
  ASSERT_TRUE(pub.wait_for_line("STARTED", 20s)) << pub.transcript();
  ASSERT_TRUE(sub.wait_for_line("RECEIVING", 10s)) << sub.transcript();
  expect_lost_in_time(pub, sub, "stream");
}

// A reliable writer that has gone quiet is alive (hrc asserts its liveliness) until it is killed.
TEST_P(KillDetection, IdleReliableWriterStaysAliveThenLostWithinLeasePlusMargin) {
  const auto& [pv, sv] = GetParam();
  const std::vector<std::string> flags{"HRC_PEER_RELIABLE=1", "HRC_PEER_IDLE=1"};
  ChildProcess sub({HRC_INTEROP_PEER, "watch-sub"}, env(sv, 90, flags));
  ChildProcess pub({HRC_INTEROP_PEER, "alive-pub"}, env(pv, 90, flags));
  ASSERT_TRUE(pub.wait_for_line("STARTED", 20s)) << pub.transcript();
  ASSERT_TRUE(sub.wait_for_line("RECEIVING", 10s)) << sub.transcript();
  ASSERT_TRUE(pub.wait_for_line("IDLE", 10s)) << pub.transcript();
  // Three leases without data: the writer must not be reported lost.
  EXPECT_FALSE(sub.wait_for_line("LOST", 3 * hrc::comm::qos::kDefaultLease)) << sub.transcript();
  expect_lost_in_time(pub, sub, "idle reliable");
}

void KillDetection::expect_lost_in_time(ChildProcess& pub, ChildProcess& sub, const char* what) {
  const auto& [pv, sv] = GetParam();
  const std::int64_t killed_at = hrc::testing::monotonic_ns();
  pub.kill(SIGKILL);
  auto lost = sub.wait_for_line("LOST", 10s);
  ASSERT_TRUE(lost) << sub.transcript();
  const std::int64_t lost_at = std::stoll(lost->substr(5));
  const auto detect = std::chrono::nanoseconds(lost_at - killed_at);
  const auto limit = hrc::comm::qos::kDefaultLease + kMargin;
  std::printf("kill-detection %s %s->%s: %.1f ms (lease %lld ms)\n", what, pv.c_str(), sv.c_str(), detect.count() / 1e6,
              static_cast<long long>(hrc::comm::qos::kDefaultLease.count()));
  RecordProperty("detect_ms", static_cast<int>(detect.count() / 1'000'000));
  EXPECT_GT(detect, 0ns);
  EXPECT_LE(detect, limit);
  EXPECT_EQ(sub.wait(10s), 0);
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, KillDetection,
                         ::testing::Values(Pair{"fastdds", "cyclonedds"}, Pair{"cyclonedds", "fastdds"},
                                           Pair{"fastdds", "fastdds"}, Pair{"cyclonedds", "cyclonedds"}),
                         [](const auto& p) { return p.param.pub + "_to_" + p.param.sub; });

}  // namespace
