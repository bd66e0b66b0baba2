// What the detector keeps after a firing: online template adaptation and re-arming with overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using namespace hrc::collaboration::trigger_fixtures;

namespace {
// Stream at 10 Hz: rest at (0, -5) for 6 frames, then repetitions k = 0..reps-1 of the semicircle
// with radius 1.1^k (the user's motion drifts 10 % per repetition), each followed by the rest.
// Returns the repetitions detected (by the frame index of the firing) and calls check() each push.
template <class Check>
std::vector<int> drifting_session(hc::TriggerDetector& det, int reps, const Check& check) {
  std::vector<int> detected;
  int frame = 0;
  const auto push = [&](const hc::Vec2& p, int rep) {
    if (det.push(0.1 * frame++, at(p.x(), p.y()))) detected.push_back(rep);
    check();
  };
  for (int i = 0; i < 6; ++i) push({0, -5}, -1);
  for (int k = 0; k < reps; ++k) {
    for (const auto& p : semicircle(std::pow(1.1, k), 20)) push(p, k);
    for (int i = 0; i < 6; ++i) push({0, -5}, k);  // the firing comes during the rest (confirm 0.2 s)
  }
  return detected;
}
}  // namespace

TEST(AdaptationTest, DriftingRepetitionsAreFollowedOnlyWithAdaptation) {
  // Every point of a repetition at radius r is >= |r - 1| from every template point, so the
  // authored template (r = 1) accepts radius <= 1.25: repetitions 0, 1, 2 (1, 1.1, 1.21), not 3..7
  // (1.33 .. 1.95). With adaptation, repetition k is compared with the adopted match of k - 1,
  // 10 % of r_{k-1} <= 0.2 away: all eight fire.
  const auto tmpl = semicircle(1.0, 20);
  const auto none = [] {};
  hc::TriggerDetector off(first_two(), tmpl, drift_config(), 10.0);
  EXPECT_EQ(drifting_session(off, 8, none), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(off.template_count(), 1u);
  EXPECT_EQ(off.adapted_count(), 0u);

  hc::TriggerConfig c = drift_config();
  c.adapt_max = 2;
  hc::TriggerDetector on(first_two(), tmpl, c, 10.0);
  EXPECT_EQ(drifting_session(on, 8, none), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(on.adapted_count(), 2u);
  EXPECT_EQ(on.template_count(), 3u);
  // Adopted templates have their own eps = a x (matched length); the authored one is unchanged.
  EXPECT_NEAR(on.threshold(), 5.0, 1e-12);
  on.clear_adapted();
  EXPECT_EQ(on.template_count(), 1u);

  // Confidence bar 0.3: only repetition 0 (an exact copy of the template, score 0) is adopted;
  // repetitions 1 and 2 fire with scores 0.4 and 0.84 but are not adopted, so the drift is lost
  // as without adaptation.
  c.adapt_confidence = 0.3;
  hc::TriggerDetector strict(first_two(), tmpl, c, 10.0);
  EXPECT_EQ(drifting_session(strict, 8, none), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(strict.adapted_count(), 1u);

  // Authored-only adoption (no chains): repetitions 1 and 2 (fired by the authored template) are
  // the adapted pair; 3 (1.33, 0.12 from 1.21) fires on an adapted one and is not adopted; 4
  // (1.46: d >= 20 x 0.254 = 5.08 > eps = 5 from 1.21) and the later ones are lost.
  c.adapt_confidence = 1.0;
  c.adapt_authored_only = true;
  hc::TriggerDetector anchored(first_two(), tmpl, c, 10.0);
  EXPECT_EQ(drifting_session(anchored, 8, none), (std::vector<int>{0, 1, 2, 3}));
}

TEST(AdaptationTest, AdaptedTemplateCountNeverExceedsTheLimit) {
  const auto tmpl = semicircle(1.0, 20);
  for (int m : {1, 2, 3}) {
    hc::TriggerConfig c = drift_config();
    c.adapt_max = m;
    // Two authored templates plus one time-scaled copy each: 4 authored rows that are never replaced.
    c.time_scales = {1.2};
    hc::TriggerDetector det(first_two(), std::vector<std::vector<hc::Vec2>>{tmpl, semicircle(1.05, 20)}, c, 10.0);
    std::size_t most = 0;
    const auto check = [&] {
      most = std::max(most, det.adapted_count());
      EXPECT_LE(det.adapted_count(), static_cast<std::size_t>(m));
      EXPECT_EQ(det.template_count(), 4u + det.adapted_count());
    };
    const auto fired = drifting_session(det, 10, check);
    EXPECT_EQ(fired.size(), 10u) << "M = " << m;
    EXPECT_EQ(most, static_cast<std::size_t>(m));  // the limit is reached (10 firings) and held
  }
  hc::TriggerConfig bad = drift_config();
  bad.adapt_max = 11;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  bad.adapt_max = 2;
  bad.adapt_confidence = 0.0;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  bad.adapt_confidence = 1.0;
  EXPECT_TRUE(static_cast<bool>(hc::validate(bad)));
}

TEST(RearmOverlapTest, AnEarlyFiringNoLongerHidesTheRepetitionsEnd) {
  // Template (0,0) (1,0) (2,0) (3,0), eps = 0.375 x 4 = 1.5, confirm 0, 10 Hz. Stream: far, then
  // (0,0) (1,0) (2,0), a pause at (2,0) for two more frames, then (3,0), then far. At frame 3 the
  // template's end is not reached yet, but d = 0 + 0 + 0 + |(2,0) - (3,0)| = 1 < 1.5: it fires
  // early (match frames 1..3, L = 0.3 s). Off: later matches start after that firing; at frame 6
  // the best is (2,0)->T0..T2, (3,0)->T3, d = 2 + 1 + 0 + 0 = 3: the repetition's end never fires.
  // Overlap 0.7 keeps floor(0.7 x 3) = 2 frames of the fired match ((1,0), (2,0)), and a later match
  // must end at or after 0.3 + 0.7 x 0.3 = 0.51 s: at frame 6 (0.6 s) the path (1,0)->T0 (cost 1),
  // (1,0)->T1, (2,0) x 3->T2, (3,0)->T3 has d = 1 and fires, starting before the first firing.
  // Overlap 0.3 keeps floor(0.9) = 0 frames: as off.
  const std::vector<hc::Vec2> tpl{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  hc::TriggerConfig c = exact_config();
  c.a = 0.375;
  const auto run = [&](const std::vector<hc::Vec9>& s) {
    hc::TriggerDetector det(first_two(), tpl, c, 10.0);
    std::vector<hc::Detection> fired;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (auto d = det.push(0.1 * static_cast<double>(i), s[i])) fired.push_back(*d);
    return fired;
  };
  const std::vector<hc::Vec9> paused{at(10, 10), at(0, 0), at(1, 0), at(2, 0), at(2, 0), at(2, 0), at(3, 0), at(10, 10)};
  for (double q : {0.0, 0.3, 0.7}) {
    c.rearm_overlap = q;
    ASSERT_TRUE(hc::validate(c));
    const auto fired = run(paused);
    ASSERT_EQ(fired.size(), q == 0.7 ? 2u : 1u) << "overlap " << q;
    EXPECT_NEAR(fired[0].time, 0.3, 1e-12);
    EXPECT_NEAR(fired[0].match_start, 0.1, 1e-12);
    EXPECT_NEAR(fired[0].distance, 1.0, 1e-12);
    if (q == 0.7) {
      EXPECT_NEAR(fired[1].time, 0.6, 1e-12);
      EXPECT_NEAR(fired[1].match_start, 0.2, 1e-12);  // before the first firing: replayed frames
      EXPECT_NEAR(fired[1].distance, 1.0, 1e-12);
    }
  }
  // Without the pause, (3,0) comes at 0.4 s: the same d = 1 path ends before 0.51 s, so the end of
  // the fired match does not fire twice.
  c.rearm_overlap = 0.7;
  EXPECT_EQ(run({at(10, 10), at(0, 0), at(1, 0), at(2, 0), at(3, 0), at(10, 10), at(10, 10)}).size(), 1u);
  expect_validation_errors(exact_config(), {
      {&hc::TriggerConfig::rearm_overlap, 0.95, "trigger.rearm_overlap must be in [0, 0.9]"},
      {&hc::TriggerConfig::rearm_overlap, -0.1, "trigger.rearm_overlap must be in [0, 0.9]"},
  });
}

TEST(RearmOverlapTest, ReplayedFramesKeepTheirVelocities) {
  // After an overlapping re-arm the detector must score the stream as fresh SPRING columns started
  // at the first kept frame, with each kept frame's original stream velocity. Reference: a
  // detector that never fires (confirm 10 s), fed the frames before the first kept one, re-armed
  // by hand (reset() keeps the velocity ring, as the firing does), then fed the rest.
  const std::vector<hc::Vec2> tpl{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  hc::TriggerConfig c = exact_config();
  c.a = 0.375;
  c.velocity_weight = 0.5;
  c.rearm_overlap = 0.7;
  std::vector<hc::Vec9> s;
  for (double x : {10.0, 0.0, 1.0, 2.0, 2.5, 3.0, 3.2, 1.0, 10.0}) s.push_back(at(x, x == 10.0 ? 10.0 : 0.0));
  const auto frame = [](double t) { return static_cast<std::size_t>(std::lround(10.0 * t)); };
  hc::TriggerDetector det(first_two(), tpl, c, 10.0);
  std::vector<double> dist(s.size());
  std::optional<hc::Detection> first;
  std::size_t fired_at = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    auto d = det.push(0.1 * static_cast<double>(i), s[i]);
    dist[i] = det.last_distance();
    if (d && !first) { first = d; fired_at = i; }
  }
  ASSERT_TRUE(first.has_value());
  const std::size_t start = frame(first->match_start), end = frame(first->match_end);
  const std::size_t keep = static_cast<std::size_t>(std::floor(0.7 * static_cast<double>(end - start + 1)));
  ASSERT_GT(keep, 0u);
  hc::TriggerConfig rc = c;
  rc.confirm_s = 10.0;
  rc.rearm_overlap = 0.0;
  hc::TriggerDetector ref(first_two(), tpl, rc, 10.0);
  const std::size_t from = end + 1 - keep;
  for (std::size_t i = 0; i < from; ++i) ref.push(0.1 * static_cast<double>(i), s[i]);
  ref.reset();
  for (std::size_t i = from; i < s.size(); ++i) {
    ref.push(0.1 * static_cast<double>(i), s[i]);
    if (i > fired_at) { EXPECT_NEAR(dist[i], ref.last_distance(), 1e-12) << "frame " << i; }
  }
}
