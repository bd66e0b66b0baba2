// Mixed-vendor interop matrix: for every vendor pair, publisher and subscriber in separate processes.
// Every topic type in three shapes (field-by-field equality after the trip), N reliable samples with
// none lost, and a transient-local late joiner that receives the last state (history and keyed instances).
#include <gtest/gtest.h>

#include <string>

#include "../support/child_process.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

struct Pair {
  std::string pub, sub;
};

std::string peer() { return HRC_INTEROP_PEER; }

std::vector<std::string> env_for(const std::string& vendor, int domain) {
  return {"HRC_DDS=" + vendor, "HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS_PROFILE=localhost"};
}

class InteropMatrix : public ::testing::TestWithParam<Pair> {};

TEST_P(InteropMatrix, EveryTypeEveryShapeAndReliableStream) {
  const auto& [pv, sv] = GetParam();
  const int domain = hrc::testing::unique_domain_id(static_cast<int>(pv.size() * 7 + sv.size()));
  constexpr int kStream = 2000;
  const auto sub_env = env_for(sv, domain), pub_env = env_for(pv, domain);
  ChildProcess sub({peer(), "matrix-sub", std::to_string(kStream)}, sub_env);
  ASSERT_TRUE(sub.wait_for_line("READY", 20s)) << sub.transcript();
  ChildProcess pub({peer(), "matrix-pub", std::to_string(kStream)}, pub_env);
  auto done = sub.wait_for_line("DONE", 90s);
  ASSERT_TRUE(done) << "subscriber:\n" << sub.transcript() << "publisher:\n" << pub.wait(5s).value_or(-1) << pub.transcript();
  const std::string t = sub.transcript();
  EXPECT_EQ(*done, "DONE ok=1") << t;
  EXPECT_EQ(t.find(" FAIL"), std::string::npos) << t;
  EXPECT_NE(t.find("STREAM received=" + std::to_string(kStream) + " expected=" + std::to_string(kStream) +
                   " in_order=1 payload_ok=1"),
            std::string::npos)
      << t;
  EXPECT_EQ(pub.wait(30s), 0) << pub.transcript();
  EXPECT_EQ(sub.wait(30s), 0) << t;
}

TEST_P(InteropMatrix, TransientLocalLateJoinerGetsLastState) {
  const auto& [pv, sv] = GetParam();
  const int domain = hrc::testing::unique_domain_id(static_cast<int>(pv.size() * 13 + sv.size() + 100));
  ChildProcess pub({peer(), "latched-pub"}, env_for(pv, domain));
  ASSERT_TRUE(pub.wait_for_line("PUBLISHED", 20s)) << pub.transcript();
  ChildProcess sub({peer(), "latched-sub"}, env_for(sv, domain));
  auto latched = sub.wait_for_line("LATCHED", 30s);
  ASSERT_TRUE(latched) << sub.transcript();
  EXPECT_EQ(*latched, "LATCHED 16 17 18 19 20");  // keep-last-5 history, in order, nothing else
  auto keyed = sub.wait_for_line("KEYED", 5s);
  ASSERT_TRUE(keyed) << sub.transcript();
  EXPECT_EQ(*keyed, "KEYED 1:4 2:4 3:4");  // one instance per robot id, each with its last value
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, InteropMatrix,
                         ::testing::Values(Pair{"fastdds", "cyclonedds"}, Pair{"cyclonedds", "fastdds"},
                                           Pair{"fastdds", "fastdds"}, Pair{"cyclonedds", "cyclonedds"}),
                         [](const auto& p) { return p.param.pub + "_to_" + p.param.sub; });

}  // namespace
