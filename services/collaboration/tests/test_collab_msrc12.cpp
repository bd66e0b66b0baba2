// Smoke test on the real MSRC-12 head+hands data (skipped if the shared data is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/msrc12.hpp"

namespace hc = hrc::collaboration;

TEST(Msrc12Test, SmokeOnePersonOneGesture) {
  const std::filesystem::path dir = std::filesystem::path(HRC_SHARED_DATA_DIR) / "msrc12-head-hands";
  if (!std::filesystem::exists(dir / "sequences.csv")) GTEST_SKIP() << "no data at " << dir;
  auto seqs = hc::load_msrc12(dir);
  ASSERT_TRUE(seqs) << seqs.error().message;
  EXPECT_GT(seqs->size(), 400u);
  const hc::Msrc12Sequence* a = nullptr;
  const hc::Msrc12Sequence* b = nullptr;
  for (const auto& s : *seqs) {
    if (s.gesture != 1 || s.person != "06") continue;
    (a ? b : a) = &s;
  }
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->clip.rate_hz, 30.0, 1e-9);
  EXPECT_GE(a->action_points.size(), 5u);
  hc::Msrc12Protocol p;
  p.trigger.a = 1.0;
  p.trigger.confirm_s = 0.2;
  auto r = hc::evaluate_msrc12_pair(*a, *b, p);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GE(static_cast<double>(r->matched), 0.5 * static_cast<double>(r->action_points));
  EXPECT_FALSE(r->progress_errors.empty());
}

namespace {
hc::Msrc12PairResult result(int gesture, std::size_t aps, std::size_t matched, std::size_t fals, double err_s) {
  hc::Msrc12PairResult r;
  r.gesture = gesture;
  r.action_points = aps;
  r.matched = matched;
  r.false_detections = fals;
  r.errors_s.assign(matched, err_s);
  return r;
}
}  // namespace

TEST(Msrc12Test, TriggerScoreIsHandComputable) {
  // 8/10 matched = 80, 1 false per 10 = 10, mean 200 ms -> 2.
  EXPECT_NEAR(hc::msrc12_trigger_score(10, 8, 1, 200.0), 68.0, 1e-12);
  EXPECT_EQ(hc::msrc12_trigger_score(0, 0, 0, 0.0), 0.0);
}

TEST(Msrc12Test, PerGestureAIsTheBestScoringCandidate) {
  std::map<double, std::vector<hc::Msrc12PairResult>> by_a;
  // G1: a = 0.5 -> 80 - 0 - 2 = 78; a = 1.0 -> 100 - 50 - 2 = 48   => 0.5
  // G2: a = 0.5 -> 50 - 0 - 2 = 48; a = 1.0 -> 100 - 10 - 2 = 88   => 1.0 (two pairs pooled)
  // G3: the same at both                                          => the smaller, 0.5
  by_a[0.5] = {result(1, 10, 8, 0, 0.2), result(2, 4, 2, 0, 0.2), result(2, 6, 3, 0, 0.2), result(3, 10, 9, 1, 0.3)};
  by_a[1.0] = {result(1, 10, 10, 5, 0.2), result(2, 4, 4, 1, 0.2), result(2, 6, 6, 0, 0.2), result(3, 10, 9, 1, 0.3)};
  const auto a = hc::choose_per_gesture_a(by_a);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.at(1), 0.5);
  EXPECT_EQ(a.at(2), 1.0);
  EXPECT_EQ(a.at(3), 0.5);
}

TEST(Msrc12Test, WithinSequenceActsOnlyOnUnseenRepetitions) {
  const std::filesystem::path dir = std::filesystem::path(HRC_SHARED_DATA_DIR) / "msrc12-head-hands";
  if (!std::filesystem::exists(dir / "sequences.csv")) GTEST_SKIP() << "no data at " << dir;
  auto seqs = hc::load_msrc12(dir);
  ASSERT_TRUE(seqs);
  const auto& s = seqs->front();
  hc::Msrc12Protocol p;
  p.templates = 3;  // authored: APs 1..3 (and the cycles 1-2, 2-3); acted: APs 4.. only
  auto r = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->action_points, s.action_points.size() - 4);
  for (double t : r->detections) EXPECT_GT(t, s.action_points[3]);
}

TEST(Msrc12Test, HighpassSubtractsTheCausalMovingAverage) {
  // Step from 0 to 1 at frame 1, frames tau x ln 2 apart: the EMA weight is 1/2 per frame, so the
  // average is 0, 0.5, 0.75, 0.875 and the output 0, 0.5, 0.25, 0.125 (every coordinate).
  hc::MotionClip c;
  c.rate_hz = 30.0;
  const double tau = 2.0, dt = tau * std::log(2.0);
  for (int i = 0; i < 4; ++i) {
    hc::MotionFrame f;
    f.t = dt * i;
    f.v = hc::Vec9::Constant(i == 0 ? 0.0 : 1.0);
    c.frames.push_back(f);
  }
  const auto h = hc::highpassed(c, tau);
  const double expected[] = {0.0, 0.5, 0.25, 0.125};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(h.frames[static_cast<std::size_t>(i)].v(k), expected[i], 1e-12) << i << "," << k;
  EXPECT_DOUBLE_EQ(h.frames[2].t, c.frames[2].t);
}
