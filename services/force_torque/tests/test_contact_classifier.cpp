#include <gtest/gtest.h>

#include "contact/contact_classifier.hpp"

namespace ft = hrc::force_torque;
using State = ft::ContactClassifier::State;

namespace {

struct ContactClassifierTest : testing::Test {
  ft::TriggerConfig cfg = [] {
    ft::TriggerConfig c;
    c.offset_samples = 10;
    c.force_threshold = 5.0;
    c.torque_threshold = 1.0;
    c.sustain_samples = 3;
    c.refractory_samples = 5;
    c.drift_alpha = 0.0;
    return c;
  }();
  std::vector<float> last_window;
  ft::ContactClassifier clf{cfg, 8, [this](const std::vector<float>& w) {
                              last_window = w;
                              return std::vector<float>{0.1f, 0.2f, 0.6f, 0.1f};
                            }};
  double t = 0.0;
  ft::SensorSample rest = [] {
    ft::SensorSample s{};
    s[0] = -3.0f;  // joint effort offset
    s[8] = 10.0f;  // fz offset (gripper + object weight)
    return s;
  }();

  std::optional<ft::ContactPrimitive> feed(float dfz, int n) {
    std::optional<ft::ContactPrimitive> out;
    for (int i = 0; i < n; ++i) {
      auto s = rest;
      s[8] += dfz;
      auto p = clf.push(t, s);
      t += 0.01;
      if (p) out = p;
    }
    return out;
  }
};

}  // namespace

TEST_F(ContactClassifierTest, DisarmedIgnoresEverything) {
  EXPECT_FALSE(feed(50.f, 100));
  EXPECT_EQ(clf.state(), State::Disarmed);
}

TEST_F(ContactClassifierTest, AcquiresOffsetThenIdles) {
  clf.armed(true);
  EXPECT_EQ(clf.state(), State::AcquiringOffset);
  EXPECT_FALSE(feed(0.f, 10));
  EXPECT_EQ(clf.state(), State::Idle);
  EXPECT_FLOAT_EQ(clf.offset()[8], 10.0f);
  EXPECT_FLOAT_EQ(clf.offset()[0], -3.0f);
}

TEST_F(ContactClassifierTest, ShortSpikeDoesNotTrigger) {
  clf.armed(true);
  (void)feed(0.f, 10);
  EXPECT_FALSE(feed(20.f, 2));  // 2 < sustain 3
  EXPECT_FALSE(feed(0.f, 20));
  EXPECT_EQ(clf.state(), State::Idle);
  EXPECT_FALSE(feed(4.f, 50));  // below threshold
}

TEST_F(ContactClassifierTest, SustainedForceTriggersAndClassifiesWindow) {
  clf.armed(true);
  (void)feed(0.f, 10);
  const double onset = t;
  EXPECT_FALSE(feed(20.f, 7));  // window of 8 not complete yet
  EXPECT_EQ(clf.state(), State::Collecting);
  const auto p = feed(20.f, 1);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->type, ft::ContactType::Shake);
  EXPECT_FLOAT_EQ(static_cast<float>(p->confidence), 0.6f);
  EXPECT_NEAR(p->onset_time, onset, 1e-9);
  ASSERT_EQ(last_window.size(), 8u * ft::kChannels);
  EXPECT_FLOAT_EQ(last_window[0], 0.0f);                         // t from window start
  EXPECT_NEAR(last_window[ft::kChannels], 0.01f, 1e-6);           // t of step 1
  EXPECT_FLOAT_EQ(last_window[1], 0.0f);                          // j0 offset removed
  EXPECT_FLOAT_EQ(last_window[9], 20.0f);                         // fz offset removed
  EXPECT_EQ(clf.state(), State::Refractory);
}

TEST_F(ContactClassifierTest, RefractoryUntilReleased) {
  clf.armed(true);
  (void)feed(0.f, 10);
  ASSERT_TRUE(feed(20.f, 8));
  EXPECT_FALSE(feed(20.f, 50));  // still pressing: no second trigger
  EXPECT_EQ(clf.state(), State::Refractory);
  EXPECT_FALSE(feed(0.f, 1));
  EXPECT_EQ(clf.state(), State::Idle);
  EXPECT_TRUE(feed(-20.f, 8));  // a second primitive
}

TEST_F(ContactClassifierTest, TorqueAloneTriggers) {
  clf.armed(true);
  (void)feed(0.f, 10);
  std::optional<ft::ContactPrimitive> p;
  for (int i = 0; i < 8; ++i) {
    auto s = rest;
    s[11] = 2.0f;  // mz twist
    if (auto q = clf.push(t, s)) p = q;
    t += 0.01;
  }
  EXPECT_TRUE(p);
}
