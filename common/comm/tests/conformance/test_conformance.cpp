// Backend conformance: the same suite, registered once per vendor (ENVIRONMENT HRC_DDS=...), in the
// spirit of test_rmw_implementation. Two participants in one process on the localhost profile.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "../support/child_process.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::comm::Participant;
using hrc::comm::ParticipantConfig;
using hrc::idl::testing::make_sample;
using hrc::idl::testing::SampleShape;
using JointState = hrc_robot::msg::JointState;
using Blob = hrc_bench::msg::Blob;

class Conformance : public ::testing::Test {
 protected:
  void SetUp() override {
    auto cfg = hrc::comm::config_from_environment();
    ASSERT_TRUE(cfg) << cfg.error().message;
    cfg->domain_id = hrc::testing::unique_domain_id(77);
    cfg->ns = "conformance";
    config_ = *cfg;
    auto a = Participant::create(config_);
    auto b = Participant::create(config_);
    ASSERT_TRUE(a) << a.error().message;
    ASSERT_TRUE(b) << b.error().message;
    writer_side_ = *a;
    reader_side_ = *b;
  }
  ParticipantConfig config_;
  std::shared_ptr<Participant> writer_side_, reader_side_;
};

TEST_F(Conformance, CallbackReceivesEqualSample) {
  std::mutex m;
  std::vector<JointState> got;
  auto sub = reader_side_->create_subscriber<JointState>("robot/joint_states", hrc::comm::qos::event(),
      [&](const JointState& js, const hrc::comm::SampleInfo& info) {
        EXPECT_GT(info.source_timestamp_ns, 0);
        std::lock_guard<std::mutex> lock(m);
        got.push_back(js);
      });
  ASSERT_TRUE(sub) << sub.error().message;
  auto pub = writer_side_->create_publisher<JointState>("robot/joint_states", hrc::comm::qos::event());
  ASSERT_TRUE(pub) << pub.error().message;
  ASSERT_TRUE(pub->wait_for_matched(1, 10s));
  ASSERT_TRUE(sub->wait_for_matched(1, 10s));
  const auto sample = make_sample<JointState>(SampleShape::MaxBound);
  ASSERT_TRUE(pub->publish(sample));
  ASSERT_TRUE(hrc::comm::wait_until([&] { std::lock_guard<std::mutex> l(m); return !got.empty(); }, 5s));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(got.front(), sample);
}

TEST_F(Conformance, TakeWithoutCallback) {
  auto sub = reader_side_->create_subscriber<Blob>("bench/blob", hrc::comm::qos::event());
  ASSERT_TRUE(sub);
  auto pub = writer_side_->create_publisher<Blob>("bench/blob", hrc::comm::qos::event());
  ASSERT_TRUE(pub->wait_for_matched(1, 10s));
  EXPECT_FALSE(sub->take());
  Blob b;
  b.seq = 42;
  b.payload = {1, 2, 3};
  ASSERT_TRUE(pub->publish(b));
  std::optional<std::pair<Blob, hrc::comm::SampleInfo>> s;
  ASSERT_TRUE(hrc::comm::wait_until([&] { return (s = sub->take()).has_value(); }, 5s));
  EXPECT_EQ(s->first, b);
}

TEST_F(Conformance, BoundViolationIsRejectedWithFieldName) {
  auto pub = writer_side_->create_publisher<JointState>("robot/joint_states", hrc::comm::qos::event());
  ASSERT_TRUE(pub);
  auto js = make_sample<JointState>(SampleShape::MaxBound);
  js.position.push_back(1.0);  // one over the bound
  auto st = pub->publish(js);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, hrc::ErrorCode::InvalidArgument);
  EXPECT_NE(st.error().message.find("position"), std::string::npos) << st.error().message;
}

TEST_F(Conformance, TopicWithTwoTypesIsAnError) {
  auto a = writer_side_->create_publisher<Blob>("clash", hrc::comm::qos::event());
  ASSERT_TRUE(a);
  auto b = writer_side_->create_publisher<JointState>("clash", hrc::comm::qos::event());
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("already has type"), std::string::npos) << b.error().message;
}

TEST_F(Conformance, MatchedCallbacksFireOnBothSides) {
  std::atomic<int> pub_matched{0}, sub_matched{0};
  hrc::comm::PublisherListener pl;
  pl.on_matched = [&](const hrc::comm::MatchedStatus& s) { pub_matched = s.current_count; };
  hrc::comm::SubscriberListener sl;
  sl.on_matched = [&](const hrc::comm::MatchedStatus& s) { sub_matched = s.current_count; };
  auto sub = reader_side_->create_subscriber<Blob>("matched", hrc::comm::qos::event(), {}, sl);
  auto pub = writer_side_->create_publisher<Blob>("matched", hrc::comm::qos::event(), pl);
  ASSERT_TRUE(sub && pub);
  EXPECT_TRUE(hrc::comm::wait_until([&] { return pub_matched == 1 && sub_matched == 1; }, 10s));
}

TEST_F(Conformance, DeadlineMissedIsReported) {
  std::atomic<int> missed{0};
  hrc::comm::SubscriberListener sl;
  sl.on_deadline_missed = [&](const hrc::comm::DeadlineStatus& s) { missed = s.total_count; };
  const auto q = hrc::comm::qos::command(100ms);
  auto sub = reader_side_->create_subscriber<Blob>("deadline", q, [](const Blob&, const hrc::comm::SampleInfo&) {}, sl);
  auto pub = writer_side_->create_publisher<Blob>("deadline", q);
  ASSERT_TRUE(sub && pub);
  ASSERT_TRUE(pub->wait_for_matched(1, 10s));
  ASSERT_TRUE(pub->publish(Blob{}));
  EXPECT_TRUE(hrc::comm::wait_until([&] { return missed >= 1; }, 3s));
}

TEST_F(Conformance, DeletedWriterIsReportedLost) {
  // Also which writer: the lost status names it as its samples did (SampleInfo::publication).
  std::atomic<int> lost{0}, alive{0};
  std::mutex m;
  hrc::comm::Guid sent_by{}, lost_writer{};
  hrc::comm::SubscriberListener sl;
  sl.on_writer_lost = [&](const hrc::comm::LivelinessStatus& s) {
    std::lock_guard<std::mutex> lock(m);
    lost_writer = s.last_publication;
    ++lost;
  };
  sl.on_liveliness_changed = [&](const hrc::comm::LivelinessStatus& s) { alive = s.alive_count; };
  auto sub = reader_side_->create_subscriber<Blob>("lost", hrc::comm::qos::event(),
                                                   [&](const Blob&, const hrc::comm::SampleInfo& info) {
                                                     std::lock_guard<std::mutex> lock(m);
                                                     sent_by = info.publication;
                                                   }, sl);
  ASSERT_TRUE(sub);
  {
    auto pub = writer_side_->create_publisher<Blob>("lost", hrc::comm::qos::event());
    ASSERT_TRUE(pub->wait_for_matched(1, 10s));
    ASSERT_TRUE(pub->publish(Blob{}));
    ASSERT_TRUE(sub->wait_for_matched(1, 5s));
    // "Lost" is about a writer the reader knew alive: wait for its first liveliness assertion.
    ASSERT_TRUE(hrc::comm::wait_until([&] { return alive.load() == 1; }, 5s));
    ASSERT_TRUE(hrc::comm::wait_until([&] {
      std::lock_guard<std::mutex> lock(m);
      return sent_by != hrc::comm::Guid{};
    }, 5s)) << "the sample was received";
  }
  EXPECT_TRUE(hrc::comm::wait_until([&] { return lost >= 1; }, 5s));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(lost_writer, sent_by) << "the lost status names the writer of the samples";
}

TEST(ConformanceConfig, UnknownProfileListsTheNamedOnes) {
  auto cfg = hrc::comm::config_from_environment().value();
  cfg.profile = "nope";
  auto p = Participant::create(cfg);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("localhost"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("multihost"), std::string::npos) << p.error().message;
}

TEST(ConformanceConfig, MultihostProfileNeedsSelfAddress) {
  auto cfg = hrc::comm::config_from_environment().value();
  cfg.profile = "multihost";
  unsetenv("HRC_DDS_SELF_IP");
  auto p = Participant::create(cfg);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("HRC_DDS_SELF_IP"), std::string::npos) << p.error().message;
}

TEST(ConformanceConfig, DomainOutOfRange) {
  auto cfg = hrc::comm::config_from_environment().value();
  cfg.domain_id = 400;
  auto p = Participant::create(cfg);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("0..232"), std::string::npos);
}

TEST(ConformanceConfig, TopicNamesFollowRos2) {
  auto cfg = hrc::comm::config_from_environment().value();
  cfg.domain_id = hrc::testing::unique_domain_id(5);
  cfg.ns = "cell1";
  auto p = Participant::create(cfg).value();
  EXPECT_EQ(p->resolve_topic("robot/joint_states"), "rt/cell1/robot/joint_states");
  EXPECT_EQ(p->resolve_topic("/tf"), "rt/tf");
}

}  // namespace
