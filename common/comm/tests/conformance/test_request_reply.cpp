// Request/reply helper (hrc/comm/request_reply.hpp) between participants of every vendor pair in one
// process: replies reach the right client, a failing handler is a clear error, a missing server times
// out, and a resent request is executed once.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>

#include "child_process.hpp"
#include "hrc/comm/request_reply.hpp"
#include "hrc_idl/all_types.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::comm::Client;
using hrc::ErrorCode;
using hrc::comm::Participant;
using hrc::comm::Server;
using hrc::comm::Vendor;
using hrc_planning::msg::PlanRequest;
using hrc_planning::msg::PlanResult;
using PlanServer = Server<PlanRequest, PlanResult>;
using PlanClient = Client<PlanRequest, PlanResult>;

struct Pair {
  Vendor client, server;
  const char* name;
};

class RequestReply : public ::testing::TestWithParam<Pair> {
 protected:
  std::shared_ptr<Participant> participant(Vendor v, int salt) {
    hrc::comm::ParticipantConfig cfg;
    cfg.vendor = v;
    cfg.domain_id = domain_;
    cfg.profile = "localhost";
    cfg.name = "rr_" + std::to_string(salt);
    auto p = Participant::create(cfg);
    EXPECT_TRUE(p) << p.error().message;
    return p ? *p : nullptr;
  }
  int domain_ = hrc::testing::unique_domain_id(17 + static_cast<int>(GetParam().name[0]) + GetParam().name[8]);
};

// The handler echoes robot_id into the result's message so that each reply can be checked.
PlanResult plan(const PlanRequest& r) {
  if (r.robot_id < 0) throw std::invalid_argument("robot_id must be >= 0");
  PlanResult out;
  out.reply.message = "robot " + std::to_string(r.robot_id) + " via " + r.planner;
  return out;
}

TEST_P(RequestReply, RepliesReachTheirOwnClientAndErrorsAreClear) {
  auto sp = participant(GetParam().server, 1);
  auto cp1 = participant(GetParam().client, 2);
  auto cp2 = participant(GetParam().client, 3);
  ASSERT_TRUE(sp && cp1 && cp2);
  auto server = PlanServer::create(*sp, "test/plan", plan);
  ASSERT_TRUE(server) << server.error().message;
  auto c1 = PlanClient::create(*cp1, "test/plan");
  auto c2 = PlanClient::create(*cp2, "test/plan");
  ASSERT_TRUE(c1 && c2);
  ASSERT_TRUE((*c1)->wait_for_service(10s));
  ASSERT_TRUE((*c2)->wait_for_service(10s));

  for (int i = 0; i < 5; ++i) {
    PlanRequest a, b;
    a.robot_id = i;
    a.planner = "ompl";
    b.robot_id = 100 + i;
    b.planner = "asp";
    auto ra = (*c1)->call(a, 5s);
    auto rb = (*c2)->call(b, 5s);
    ASSERT_TRUE(ra) << ra.error().message;
    ASSERT_TRUE(rb) << rb.error().message;
    EXPECT_EQ(ra->reply.message, "robot " + std::to_string(i) + " via ompl");
    EXPECT_EQ(rb->reply.message, "robot " + std::to_string(100 + i) + " via asp");
    EXPECT_EQ(ra->reply.client_id, cp1->guid());
    EXPECT_EQ(rb->reply.client_id, cp2->guid());
  }

  PlanRequest bad;
  bad.robot_id = -1;
  auto rf = (*c1)->call(bad, 5s);
  ASSERT_FALSE(rf);
  EXPECT_EQ(rf.error().code, ErrorCode::Unavailable);
  EXPECT_NE(rf.error().message.find("robot_id must be >= 0"), std::string::npos) << rf.error().message;
  EXPECT_NE(rf.error().message.find("test/plan"), std::string::npos) << rf.error().message;
  EXPECT_EQ((*server)->executed(), 11u);
}

TEST_P(RequestReply, NoServerTimesOutNamingTheService) {
  auto cp = participant(GetParam().client, 4);
  ASSERT_TRUE(cp);
  auto c = PlanClient::create(*cp, "test/absent");
  ASSERT_TRUE(c);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = (*c)->call(PlanRequest{}, 600ms, 100ms);
  const auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Timeout);
  EXPECT_NE(r.error().message.find("test/absent"), std::string::npos) << r.error().message;
  EXPECT_GE(took, 600ms);
  EXPECT_LT(took, 3s);
}

// A server that appears after the first request was sent: the client's resends reach it, and the
// request is executed once although the server may see it several times.
TEST_P(RequestReply, LateServerGetsTheResentRequestAndExecutesItOnce) {
  auto cp = participant(GetParam().client, 5);
  auto sp = participant(GetParam().server, 6);
  ASSERT_TRUE(cp && sp);
  auto c = PlanClient::create(*cp, "test/late");
  ASSERT_TRUE(c);
  std::atomic<int> handled{0};
  std::unique_ptr<PlanServer> server;
  std::thread starter([&] {
    std::this_thread::sleep_for(300ms);  // the scenario itself: the server starts after the call
    auto s = PlanServer::create(*sp, "test/late", [&](const PlanRequest& r) {
      ++handled;
      return plan(r);
    });
    if (s) server = std::move(*s);
  });
  PlanRequest req;
  req.robot_id = 7;
  auto r = (*c)->call(req, 10s, 50ms);
  starter.join();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->reply.message, "robot 7 via ");
  EXPECT_EQ(handled.load(), 1);
  ASSERT_TRUE(server);
  EXPECT_EQ(server->executed(), 1u);
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, RequestReply,
                         ::testing::Values(Pair{Vendor::FastDds, Vendor::CycloneDds, "fastdds_to_cyclonedds"},
                                           Pair{Vendor::CycloneDds, Vendor::FastDds, "cyclonedds_to_fastdds"},
                                           Pair{Vendor::FastDds, Vendor::FastDds, "fastdds_to_fastdds"},
                                           Pair{Vendor::CycloneDds, Vendor::CycloneDds, "cyclonedds_to_cyclonedds"}),
                         [](const auto& p) { return std::string(p.param.name); });

}  // namespace
