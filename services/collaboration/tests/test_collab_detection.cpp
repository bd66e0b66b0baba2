// Trigger detection and progress estimation on generated GhostAR-protocol takes (seeded).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <random>
#include <string>

#include "core/eval_metrics.hpp"
#include "core/score_baseline.hpp"
#include "core/take_generator.hpp"

namespace hc = hrc::collaboration;

namespace {

struct Figures {
  double detected_pct, within_pct, mean_ms, progress_pct;
};

Figures run(const hc::GeneratorConfig& g, const hc::ModelConfig& cfg, double act_rate_hz = 0.0) {
  auto users = hc::generate_takes(g);
  EXPECT_TRUE(users.has_value());
  std::vector<hc::PairEval> pairs;
  for (auto& takes : *users)
    for (std::size_t i = 0; i < takes.size(); ++i)
      for (std::size_t j = 0; j < takes.size(); ++j) {
        if (i == j) continue;
        hc::Take act = takes[j];
        if (act_rate_hz > 0) act.clip = hc::resample(act.clip, act_rate_hz).value();
        auto r = hc::evaluate_pair(takes[i], act, cfg);
        EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
        if (r) pairs.push_back(std::move(*r));
      }
  const auto s = hc::summarize(pairs);
  return {s["triggers"]["detected_pct"].get<double>(), s["triggers"]["within_window_pct"].get<double>(),
          s["triggers"]["error_ms"]["mean"].get<double>(), s["progress"]["error_pct"]["mean"].get<double>()};
}

/// One out-of-range value of a TriggerConfig field and the validation message it must give.
struct BadField {
  double hc::TriggerConfig::*field;
  double value;
  const char* message;
};

/// Sets each case's field on a copy of `base` (which must validate) and expects validate() to fail
/// with exactly the case's message.
void expect_validation_errors(const hc::TriggerConfig& base, std::initializer_list<BadField> cases) {
  EXPECT_TRUE(static_cast<bool>(hc::validate(base)));
  for (const auto& k : cases) {
    hc::TriggerConfig c = base;
    c.*k.field = k.value;
    const auto st = hc::validate(c);
    EXPECT_EQ(st ? std::string() : st.error().message, k.message) << k.value;
  }
}

}  // namespace

TEST(DetectionTest, GeneratedTakesMeetTargets) {
  hc::GeneratorConfig g;
  g.users = 3;
  g.seed = 7;
  const auto f = run(g, hc::ModelConfig{});
  EXPECT_GE(f.detected_pct, 99.0);
  EXPECT_GE(f.within_pct, 97.0);
  EXPECT_LE(f.mean_ms, 300.0);
  EXPECT_LE(f.progress_pct, 5.0);
}

TEST(DetectionTest, RobustToPausesAndSpeedChanges) {
  hc::GeneratorConfig g;
  g.users = 2;
  g.seed = 11;
  g.pause_prob = 1.0;          // a pause in every rest and synchronize segment
  g.gesture_pause_prob = 0.5;  // and hesitations inside half of the gestures
  g.take_speed_sd = 0.3;       // doubled speed variation between takes
  const auto f = run(g, hc::ModelConfig{});
  EXPECT_GE(f.detected_pct, 97.0);
  EXPECT_LE(f.mean_ms, 400.0);
  EXPECT_LE(f.progress_pct, 7.0);
}

TEST(DetectionTest, ActingAtAnotherRateIsResampled) {
  hc::GeneratorConfig g;
  g.users = 1;
  g.seed = 3;
  const auto f = run(g, hc::ModelConfig{}, 60.0);  // authored at 90 Hz, acted at 60 Hz
  EXPECT_GE(f.detected_pct, 97.0);
  EXPECT_LE(f.progress_pct, 6.0);
}

TEST(DetectionTest, StillUserNeverTriggers) {
  hc::GeneratorConfig g;
  g.users = 1;
  auto users = hc::generate_takes(g).value();
  const auto& take = users[0][0];
  auto clip = take.clip;
  auto seq = hc::sequence_from_labels(clip, take.labels).value();
  const auto& g2 = seq.groups()[1];
  auto pg = hc::pca_project(clip, g2.begin, g2.end).value();
  hc::TriggerDetector det(pg.projection, pg.curve, hc::TriggerConfig{}, clip.rate_hz);
  const hc::Vec9 still = clip.frames[clip.index_at(take.labels.groups[1].start)].v;
  for (int k = 0; k < 900; ++k) EXPECT_FALSE(det.push(k / 90.0, still).has_value());
}

TEST(DetectionTest, ProgressFollowsTheGroupItself) {
  hc::GeneratorConfig g;
  g.users = 1;
  auto take = hc::generate_takes(g).value()[0][0];
  auto seq = hc::sequence_from_labels(take.clip, take.labels).value();
  for (const auto& grp : seq.groups()) {
    if (grp.type != hc::GroupType::Synchronize) continue;
    auto pg = hc::pca_project(take.clip, grp.begin, grp.end).value();
    hc::ProgressEstimator est(pg.projection, pg.curve, {});
    double worst = 0;
    for (std::size_t i = grp.begin; i < grp.end; ++i) {
      const double p = est.push(take.clip.frames[i].v);
      worst = std::max(worst, std::abs(p - static_cast<double>(i - grp.begin + 1) / static_cast<double>(grp.size())));
    }
    EXPECT_LT(worst, 0.05) << grp.name;
    EXPECT_NEAR(est.progress(), 1.0, 1e-9);
  }
}

TEST(GeneratorTest, IsDeterministicAndLabelled) {
  hc::GeneratorConfig g;
  g.users = 2;
  auto a = hc::generate_takes(g).value();
  auto b = hc::generate_takes(g).value();
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(a[0].size(), 4u);
  EXPECT_EQ(a[1][2].clip.frames[100].v, b[1][2].clip.frames[100].v);
  ASSERT_EQ(a[0][0].labels.groups.size(), 8u);  // G1..G6 + S1, S2
  EXPECT_NEAR(a[0][0].clip.rate_hz, 90.0, 1e-9);
  g.users = 0;
  EXPECT_FALSE(hc::generate_takes(g).has_value());
}

namespace {
// Projection that keeps the first two coordinates (head x, y): project(v) = (v0, v1).
hc::PcaProjection first_two() {
  hc::PcaProjection p;
  p.p(0, 0) = p.p(1, 1) = 1.0;
  p.spread = 1.0;
  return p;
}
hc::Vec9 at(double x, double y) {
  hc::Vec9 v = hc::Vec9::Zero();
  v(0) = x;
  v(1) = y;
  return v;
}
hc::TriggerConfig exact_config() {
  hc::TriggerConfig c;
  c.threshold = hc::ThresholdMode::Absolute;
  c.a = 0.5;  // eps = 1.5 for 3-frame templates
  c.confirm_s = 0.0;
  c.tail_fraction = 0.0;
  c.min_duration_ratio = 0.0;
  return c;
}
std::vector<std::optional<hc::Detection>> feed(hc::TriggerDetector& det) {
  // far, far, then template B exactly ((0,0), (0,1), (0,2)), then far again; 10 Hz.
  const std::vector<hc::Vec9> s{at(10, 10), at(10, 10), at(0, 0), at(0, 1), at(0, 2), at(10, 10)};
  std::vector<std::optional<hc::Detection>> out;
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(det.push(0.1 * static_cast<double>(i), s[i]));
  return out;
}
}  // namespace

TEST(MultiTemplateTest, FiresOnTheBestMatchingTemplate) {
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {0, 1}, {0, 2}};
  // eps = 0.3 * 3 = 0.9. Template A alone: any alignment must match (2,0) to a stream frame, the
  // nearest is (0,0) at distance 2 > eps, so it never fires. Template B: d = 3 at (0,0), 1 at (0,1)
  // ((0,2) matched to (0,1)), 0 at (0,2); confirm 0 s fires at once, so only at (0,2).
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  hc::TriggerDetector only_a(first_two(), a, c, 10.0);
  for (const auto& d : feed(only_a)) EXPECT_FALSE(d.has_value());
  for (int order = 0; order < 2; ++order) {
    hc::TriggerDetector both(first_two(), order == 0 ? std::vector<std::vector<hc::Vec2>>{a, b}
                                                     : std::vector<std::vector<hc::Vec2>>{b, a},
                             c, 10.0);
    EXPECT_EQ(both.template_count(), 2u);
    const auto dets = feed(both);
    ASSERT_TRUE(dets[4].has_value()) << "order " << order;  // at (0, 2), distance min(d_A, d_B) = d_B = 0
    EXPECT_DOUBLE_EQ(dets[4]->distance, 0.0);
    EXPECT_NEAR(dets[4]->match_start, 0.2, 1e-12);
    EXPECT_EQ(both.best_template(), order == 0 ? 1u : 0u);
    for (std::size_t i = 0; i < dets.size(); ++i)
      if (i != 4) { EXPECT_FALSE(dets[i].has_value()) << i; }
  }
}

TEST(MultiTemplateTest, AddedTemplateUsesItsOwnEpsFactor) {
  // Stream: far, far, then template B shifted by (0, 0.2), then far. Every template point is at
  // least 0.2 from every stream frame, so d_B >= 0.6, reached at (0, 2.2) (diagonal path). At
  // (0, 1.2) d_B = 0.2 + 0.2 + 0.8 = 1.2. eps = 0.3 x 3 = 0.9: with factor 1 the score at (0, 2.2)
  // is 0.67 and it fires there only; with factor 0.5 (eps 0.45) it is 1.33 and never fires.
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {0, 1}, {0, 2}};
  const std::vector<hc::Vec9> s{at(10, 10), at(10, 10), at(0, 0.2), at(0, 1.2), at(0, 2.2), at(10, 10)};
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  for (double factor : {1.0, 0.5}) {
    hc::TriggerDetector det(first_two(), a, c, 10.0);
    det.add_template(b, factor);
    ASSERT_EQ(det.template_count(), 2u);
    EXPECT_NEAR(det.tail_limit(1), factor * det.tail_limit(0), 1e-12);  // same length: the factor alone
    EXPECT_EQ(det.adapted_count(), 0u);                                  // it counts as authored
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto d = det.push(0.1 * static_cast<double>(i), s[i]);
      if (i == 3) { EXPECT_NEAR(det.last_score(), 1.2 / (0.9 * factor), 1e-12); }
      const bool fires = factor == 1.0 && i == 4;
      ASSERT_EQ(d.has_value(), fires) << "factor " << factor << " frame " << i;
      if (fires) {
        EXPECT_NEAR(d->distance, 0.6, 1e-12);
        EXPECT_NEAR(d->score, 0.6 / 0.9, 1e-12);  // the firing carries its template's score
        EXPECT_EQ(det.best_template(), 1u);
      }
    }
  }
}

TEST(MultiTemplateTest, ScoresAreNormalisedByEachTemplatesThreshold) {
  // Stream (i, 0.3), i = 0..5. Six-frame template (i, 0): every local cost is 0.3, d = 1.8, eps = 3,
  // score 0.6. Three-frame template (3..5, 0.7): local costs >= 0.4, d = 1.2, eps = 1.5, score 0.8.
  // The raw distance prefers the short template, the normalised score the long one.
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 10.0;  // never confirm: look at the score only
  const std::vector<hc::Vec2> s6{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}}, s3{{3, 0.7}, {4, 0.7}, {5, 0.7}};
  hc::TriggerDetector det(first_two(), std::vector<std::vector<hc::Vec2>>{s3, s6}, c, 10.0);
  for (int i = 0; i < 6; ++i) det.push(0.1 * i, at(i, 0.3));
  EXPECT_NEAR(det.last_score(), 0.6, 1e-12);
  EXPECT_NEAR(det.last_distance(), 1.8, 1e-12);
  EXPECT_EQ(det.best_template(), 1u);
  EXPECT_NEAR(det.threshold(), 1.5, 1e-12);  // eps of the first template
}

namespace {
// A straight group (0.05 i, 0), i < n, for the progress tests.
std::vector<hc::Vec2> progress_ramp(std::size_t n) {
  std::vector<hc::Vec2> ramp;
  for (std::size_t i = 0; i < n; ++i) ramp.emplace_back(0.05 * static_cast<double>(i), 0.0);
  return ramp;
}
hc::ProgressConfig smoothing_config(double t) {
  hc::ProgressConfig c;
  c.smoothing = t;
  return c;
}
}  // namespace

TEST(ProgressSmoothingTest, ExactTempoIsTrackedExactlyAndAPauseSlowsTheOutput) {
  const std::size_t n = 60;
  const auto ramp = progress_ramp(n);
  const hc::ProgressConfig raw, smooth = smoothing_config(0.3);
  hc::ProgressEstimator er(first_two(), ramp, raw), es(first_two(), ramp, smooth);
  for (std::size_t i = 0; i < n / 2; ++i) {  // authored tempo: the DTW argmin is i + 1, the tracker stays on it
    EXPECT_NEAR(es.push(at(ramp[i].x(), 0)), static_cast<double>(i + 1) / n, 1e-12);
    er.push(at(ramp[i].x(), 0));
  }
  const double mid = es.progress();
  std::vector<double> during;
  for (std::size_t i = 0; i < n; ++i) {  // pause at the middle pose for one group length
    er.push(at(ramp[n / 2 - 1].x(), 0));
    during.push_back(es.push(at(ramp[n / 2 - 1].x(), 0)));
  }
  EXPECT_NEAR(er.progress(), 0.5, 1e-12);  // unsmoothed: stays at the pose
  const double first_half = during[n / 2 - 1] - mid, second_half = during.back() - during[n / 2 - 1];
  EXPECT_GT(first_half, 0.0);               // the tracker coasts at the authored tempo for a while...
  EXPECT_LT(during.back(), 0.75);           // ...less far than a clock (which would reach 1.0)
  EXPECT_LT(second_half, first_half);       // and decelerates
}

TEST(ProgressSmoothingTest, TrackerStartedAtTheUsersTempoFollowsATwiceFasterUser) {
  // The user moves at 2x the authored tempo (frame k at ramp[2k + 1]); the raw DTW argmin is then
  // 2k + 2 (checked below), i.e. progress 2 (k + 1) / n. A tracker started at tempo 2 predicts
  // exactly that, so its innovation stays 0 and it equals the truth; started at the authored
  // tempo it lags behind.
  const std::size_t n = 60;
  const auto ramp = progress_ramp(n);
  const hc::ProgressConfig raw, smooth = smoothing_config(0.3);
  hc::ProgressEstimator er(first_two(), ramp, raw), fast(first_two(), ramp, smooth), slow(first_two(), ramp, smooth);
  fast.reset(2.0);
  slow.reset(0.0);  // not positive: the authored tempo
  double lag = 0.0;
  for (std::size_t k = 0; k < n / 2; ++k) {
    const auto v = at(ramp[2 * k + 1].x(), 0);
    const double truth = 2.0 * static_cast<double>(k + 1) / n;
    ASSERT_NEAR(er.push(v), truth, 1e-12) << k;
    EXPECT_NEAR(fast.push(v), truth, 1e-12) << k;
    lag += truth - slow.push(v);
  }
  EXPECT_GT(lag / static_cast<double>(n / 2), 0.05);  // the authored-tempo start lags by > 5 % on average
}

TEST(SlopeConstraintTest, TwiceFasterFiresFiveTimesFasterDoesNot) {
  // Template (i, 0), i = 0..9, 10 Hz: 1 s. Stream: far (-20, 0) frames, the gesture, far (30, 30).
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  const auto fires = [&](const hc::TriggerConfig& c, const std::vector<double>& gesture) {
    hc::TriggerDetector det(first_two(), y, c, 10.0);
    std::vector<double> xs{-20, -20};
    xs.insert(xs.end(), gesture.begin(), gesture.end());
    std::optional<hc::Detection> first;
    for (std::size_t i = 0; i < xs.size() + 2; ++i) {
      auto d = det.push(0.1 * static_cast<double>(i), i < xs.size() ? at(xs[i], 0) : at(30, 30));
      if (d && !first) first = d;
    }
    return first;
  };
  const std::vector<double> twice{0.5, 2.5, 4.5, 6.5, 8.5}, five{2, 7};
  hc::TriggerConfig c = exact_config();
  c.max_speedup = 3;
  // 2x: each frame covers two samples at cost 0.5, d = 10 x 0.5 = 5 < eps = 0.6 x 10; after frame 6.5
  // the best d is 8 (9 matched to 6.5 costs 2.5), so it fires at 8.5 (t = 0.6 s), start 0.5 at t = 0.2 s.
  c.a = 0.6;
  auto d2 = fires(c, twice);
  ASSERT_TRUE(d2.has_value());
  EXPECT_DOUBLE_EQ(d2->distance, 5.0);
  EXPECT_NEAR(d2->match_end, 0.6, 1e-12);
  EXPECT_NEAR(d2->match_start, 0.2, 1e-12);
  // The duration gate at 0.6 x template would reject it: 0.5 s matched against 1 s.
  hc::TriggerConfig gated = exact_config();
  gated.a = 0.6;
  gated.min_duration_ratio = 0.6;
  EXPECT_FALSE(fires(gated, twice).has_value());
  // 5x: two frames, d = 12 unconstrained, below eps = 1.5 x 10 = 15: fires without the constraint,
  // not with max_speedup 3 (two frames cover at most 6 samples; including a far frame costs > 20).
  c.a = 1.5;
  hc::TriggerConfig free = c;
  free.max_speedup = 0;
  auto d5 = fires(free, five);
  ASSERT_TRUE(d5.has_value());
  EXPECT_DOUBLE_EQ(d5->distance, 12.0);
  EXPECT_FALSE(fires(c, five).has_value());
  hc::TriggerConfig bad = c;
  bad.max_speedup = 11;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  EXPECT_TRUE(static_cast<bool>(hc::validate(c)));
}

TEST(VelocityFeatureTest, CurveVelocityIsTheHandComputedDifference) {
  const std::vector<hc::Vec2> c{{0, 0}, {1, 0}, {3, 1}, {6, 3}};
  const auto v1 = hc::curve_velocity(c, 10.0, 1);  // (y_i - y_{i-1}) x 10 Hz, v_0 = v_1
  ASSERT_EQ(v1.size(), 4u);
  EXPECT_TRUE(v1[0].isApprox(hc::Vec2(10, 0)));
  EXPECT_TRUE(v1[1].isApprox(hc::Vec2(10, 0)));
  EXPECT_TRUE(v1[2].isApprox(hc::Vec2(20, 10)));
  EXPECT_TRUE(v1[3].isApprox(hc::Vec2(30, 20)));
  const auto v2 = hc::curve_velocity(c, 10.0, 2);  // (y_i - y_{i-2}) x 10 / 2
  EXPECT_TRUE(v2[2].isApprox(hc::Vec2(15, 5)));
  EXPECT_TRUE(v2[3].isApprox(hc::Vec2(25, 15)));
  EXPECT_TRUE(v2[0].isApprox(hc::Vec2(15, 5)));
  EXPECT_TRUE(v2[1].isApprox(hc::Vec2(15, 5)));
  for (const auto& v : hc::curve_velocity({{1, 1}}, 10.0, 1)) EXPECT_TRUE(v.isZero());
}

TEST(VelocityFeatureTest, SpringAddsTheWeightedVelocityCost) {
  // One-sample template y = (0, 0), dy = (1, 0), w = 2: d = |x| + 2 |dx - (1, 0)| (no warping possible).
  hc::Spring one({{0, 0}});
  one.set_velocity({{1, 0}}, 2.0);
  EXPECT_DOUBLE_EQ(one.push(hc::Vec2(0, 0), hc::Vec2(0, 0)), 2.0);
  EXPECT_DOUBLE_EQ(one.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 5.0);
  // Two samples y = (0,0), (1,0), dy = (10,0) both, w = 0.5; stream (0,0) dx (0,0), then (1,0) dx (10,0).
  // d(1,1) = 0 + 0.5 x 10 = 5; d(2,1) = 1 + 0 (star) = 1; d(2,2) = 0 + min(5, d(1,2) = 1 + 5 + 5, 1) = 1.
  hc::Spring two({{0, 0}, {1, 0}});
  two.set_velocity({{10, 0}, {10, 0}}, 0.5);
  two.push(hc::Vec2(0, 0), hc::Vec2(0, 0));
  EXPECT_DOUBLE_EQ(two.push(hc::Vec2(1, 0), hc::Vec2(10, 0)), 1.0);
  // Without the channel, push(x, dx) is push(x); a size mismatch turns it off.
  hc::Spring plain({{0, 0}, {1, 0}});
  plain.set_velocity({{10, 0}}, 0.5);
  EXPECT_FALSE(plain.has_velocity());
  EXPECT_DOUBLE_EQ(plain.push(hc::Vec2(5, 0), hc::Vec2(99, 0)), 9.0);  // 5 + 4
}

TEST(VelocityFeatureTest, AllSpringVariantsAgreeWithTheVelocityChannel) {
  // Unconstrained, with tail tracking, and slope-constrained with R >= m (no effective limit).
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  std::vector<hc::Vec2> y, yv;
  for (int i = 0; i < 12; ++i) { y.emplace_back(n01(rng), n01(rng)); yv.emplace_back(n01(rng), n01(rng)); }
  hc::Spring a(y), b(y, 0.3), c(y, 0.3, 12);
  for (auto* s : {&a, &b, &c}) s->set_velocity(yv, 0.7);
  for (int t = 0; t < 60; ++t) {
    const hc::Vec2 x(n01(rng), n01(rng)), dx(n01(rng), n01(rng));
    const double da = a.push(x, dx), db = b.push(x, dx), dc = c.push(x, dx);
    EXPECT_NEAR(da, db, 1e-9) << t;
    EXPECT_NEAR(da, dc, 1e-9) << t;
  }
}

TEST(VelocityFeatureTest, DetectorUsesStreamDifferencesAndScalesEps) {
  // Template (i, 0), i = 0..9 at 10 Hz: velocity (10, 0) everywhere, vspread = 10, spread 1, so the
  // velocity weight is w x 1 / 10. Stream at the template's speed (led in by (-2,0), (-1,0)): every
  // position and velocity matches, d = 0. At twice the speed, the positions still match on a path
  // but the velocities (20, 0) cost w / 10 x 10 = w per matched frame.
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 10.0;  // never fire: look at the distance
  c.velocity_weight = 1.0;
  hc::TriggerDetector det(first_two(), y, c, 10.0);
  EXPECT_NEAR(det.threshold(), 2.0 * 0.5 * 10, 1e-12);  // (1 + w) a n
  int k = 0;
  for (int i = -2; i < 10; ++i) det.push(0.1 * k++, at(i, 0));
  EXPECT_NEAR(det.last_distance(), 0.0, 1e-12);
  hc::TriggerDetector fast(first_two(), y, c, 10.0);
  hc::TriggerConfig c0 = c;
  c0.velocity_weight = 0.0;
  hc::TriggerDetector fast0(first_two(), y, c0, 10.0);
  k = 0;
  for (int i = -4; i < 10; i += 2) { fast.push(0.1 * k, at(i, 0)); fast0.push(0.1 * k, at(i, 0)); ++k; }
  // Positions alone: stream 0, 2, 4, 6, 8 against 0..9: samples 1, 3, 5, 7 cost 1 each, 9 costs 1: d = 5.
  EXPECT_NEAR(fast0.last_distance(), 5.0, 1e-12);
  // With velocities: each of the >= 10 cells of a path costs 1 more; the 10-cell path above: 5 + 10.
  EXPECT_NEAR(fast.last_distance(), 15.0, 1e-12);
  hc::TriggerConfig bad = c;
  bad.velocity_weight = 11;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  bad = c;
  bad.velocity_lag = 0;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
}

TEST(TimeScaleTest, ResampledCurvesKeepEndsAndInterpolate) {
  const std::vector<hc::Vec2> c{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}};
  const auto half = hc::time_scaled(c, 0.5);  // round(2.5) = 3 samples at index 0, 2, 4
  ASSERT_EQ(half.size(), 3u);
  EXPECT_TRUE(half[1].isApprox(hc::Vec2(2, 0)));
  EXPECT_TRUE(half[2].isApprox(hc::Vec2(4, 0)));
  const auto twice = hc::time_scaled(c, 2.0);  // 10 samples, step 4 / 9
  ASSERT_EQ(twice.size(), 10u);
  EXPECT_TRUE(twice[0].isApprox(hc::Vec2(0, 0)));
  EXPECT_NEAR(twice[1](0), 4.0 / 9.0, 1e-12);
  EXPECT_NEAR(twice[9](0), 4.0, 1e-12);
  EXPECT_EQ(hc::time_scaled(c, 1.0).size(), 5u);
}

TEST(TimeScaleTest, HalfLengthTemplateCatchesATwiceFasterGestureThroughTheDurationGate) {
  // As SlopeConstraintTest: the 2x faster repetition 0.5, 2.5, .., 8.5 is rejected by the 0.6
  // duration gate against the 1 s template. A 0.5x template (0, 2.25, 4.5, 6.75, 9; 0.5 s) matches it
  // diagonally with d = 0.5 + 0.25 + 0 + 0.25 + 0.5 = 1.5 < eps = 0.6 x 5, and 0.5 s >= 0.6 x 0.5 s.
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  hc::TriggerConfig c = exact_config();
  c.a = 0.6;
  c.min_duration_ratio = 0.6;
  c.time_scales = {0.5};
  hc::TriggerDetector det(first_two(), y, c, 10.0);
  EXPECT_EQ(det.template_count(), 2u);
  const std::vector<double> xs{-20, -20, 0.5, 2.5, 4.5, 6.5, 8.5, 30, 30};
  std::optional<hc::Detection> first;
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (auto d = det.push(0.1 * static_cast<double>(i), at(xs[i], xs[i] == 30 ? 30 : 0)); d && !first) first = d;
  ASSERT_TRUE(first.has_value());
  EXPECT_DOUBLE_EQ(first->distance, 1.5);
  EXPECT_NEAR(first->match_end, 0.6, 1e-12);
  EXPECT_EQ(det.best_template(), 1u);
  hc::TriggerConfig bad = c;
  bad.time_scales = {0.1};
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
}

TEST(VelocityFeatureTest, EndGateOnPositionsOnlyLeavesTheVelocityTermOut) {
  // One-sample template, tail = whole template: tail mean cost = the local cost of the last cell.
  // x = (3, 4), y = (0, 0): position cost 5; velocity cost 2 x |(1, 0) - (0, 0)| = 2.
  for (bool positions_only : {false, true}) {
    hc::Spring sp({{0, 0}}, 1.0);
    sp.set_velocity({{0, 0}}, 2.0, positions_only);
    EXPECT_DOUBLE_EQ(sp.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 7.0);
    EXPECT_DOUBLE_EQ(sp.tail_mean_cost(), positions_only ? 5.0 : 7.0);
    hc::Spring sc({{0, 0}}, 1.0, 2);  // slope-constrained variant
    sc.set_velocity({{0, 0}}, 2.0, positions_only);
    EXPECT_DOUBLE_EQ(sc.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 7.0);
    EXPECT_DOUBLE_EQ(sc.tail_mean_cost(), positions_only ? 5.0 : 7.0);
  }
}

namespace {
// Semicircle of radius r through n samples: (r cos(pi s), r sin(pi s)), s = 0..1.
std::vector<hc::Vec2> semicircle(double r, int n) {
  std::vector<hc::Vec2> c;
  for (int i = 0; i < n; ++i) {
    const double s = 3.14159265358979 * i / (n - 1);
    c.emplace_back(r * std::cos(s), r * std::sin(s));
  }
  return c;
}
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
hc::TriggerConfig drift_config() {
  hc::TriggerConfig c = exact_config();
  c.a = 0.25;  // eps = 0.25 x 20 = 5; a repetition at radius r costs >= 20 |r - 1|
  c.confirm_s = 0.2;
  return c;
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

TEST(ScoreBaselineTest, QuantileIsTheBinCentreOfTheHandComputedOrderStatistic) {
  using B = hc::ScoreBaseline;
  const auto centre = [](double x) { return B::bin_centre(B::bin_of(x)); };
  B b(5);
  EXPECT_EQ(b.quantile(0.5), 0.0);  // empty
  for (double x : {3.0, 1.0, 2.0, 5.0, 4.0}) b.push(x);
  EXPECT_EQ(b.size(), 5u);
  // Sorted 1 2 3 4 5: median = 3rd (ceil(0.5 x 5)), 0.75-quantile = 4th, 0.05 -> 1st, 1 -> 5th.
  EXPECT_DOUBLE_EQ(b.quantile(0.5), centre(3.0));
  EXPECT_DOUBLE_EQ(b.quantile(0.75), centre(4.0));
  EXPECT_DOUBLE_EQ(b.quantile(0.05), centre(1.0));
  EXPECT_DOUBLE_EQ(b.quantile(1.0), centre(5.0));
  // The window slides: 6 pushes out the oldest (3): 1 2 4 5 6 -> median 4.
  b.push(6.0);
  EXPECT_EQ(b.size(), 5u);
  EXPECT_DOUBLE_EQ(b.quantile(0.5), centre(4.0));
  // Bins are 1000^(1/96) = 7.5 % wide, so a centre is within 3.7 % of every value in its bin.
  for (double x : {0.11, 0.5, 1.0, 1.37, 2.0, 9.9, 42.0, 99.0}) EXPECT_NEAR(centre(x) / x, 1.0, 0.037) << x;
  // Out of range and NaN fall into the end bins.
  EXPECT_EQ(B::bin_of(0.0), 0);
  EXPECT_EQ(B::bin_of(1e9), B::kBins - 1);
  EXPECT_EQ(B::bin_of(std::nan("")), B::kBins - 1);
  b.clear();
  EXPECT_EQ(b.size(), 0u);
}

namespace {
// Session at 10 Hz: a lead-in rest at (0, -5), then reps semicircles of radius r, each followed by
// 40 rest frames. Returns the repetitions that fired.
// delays (if given) collects firing time - match end of each firing.
std::vector<int> scaled_session(hc::TriggerDetector& det, int reps, double r, int lead_in,
                                std::vector<double>* delays = nullptr) {
  std::vector<int> fired;
  int frame = 0;
  const auto push = [&](const hc::Vec2& p, int rep) {
    if (auto d = det.push(0.1 * frame++, at(p.x(), p.y()))) {
      fired.push_back(rep);
      if (delays) delays->push_back(d->time - d->match_end);
    }
  };
  for (int i = 0; i < lead_in; ++i) push({0, -5}, -1);
  for (int k = 0; k < reps; ++k) {
    for (const auto& p : semicircle(r, 20)) push(p, k);
    for (int i = 0; i < 40; ++i) push({0, -5}, k);
  }
  return fired;
}
hc::TriggerConfig relative_config() {
  hc::TriggerConfig c = drift_config();  // eps = 5 for the 20-sample semicircle, confirm 0.2 s
  c.tail_fraction = 0.2;                 // end gate limit eps / n = 0.25 per sample
  c.relative_ratio = 0.5;
  c.relative_max_score = 2.0;
  c.relative_window_s = 10.0;  // 100 frames; used from 50 on
  return c;
}
}  // namespace

TEST(RelativeAcceptanceTest, RepetitionsScoringAboveOneFireOnlyWithTheOptionOn) {
  // Every repetition has radius 1.4: each sample is 0.4 from the template, d = 20 x 0.4 = 8,
  // score 1.6 (and tail cost 0.4 > the unscaled end gate limit 0.25). Between repetitions the rest
  // scores far higher (2.6 .. 22), so the running median B is above 1.6 / rho = 3.2 and the level
  // is 1.76-2: the end gate limit becomes 0.44-0.5 and every repetition fires.
  const auto tmpl = semicircle(1.0, 20);
  hc::TriggerConfig off_cfg = relative_config();
  off_cfg.relative_ratio = 0.0;
  hc::TriggerDetector off(first_two(), tmpl, off_cfg, 10.0);
  EXPECT_TRUE(scaled_session(off, 8, 1.4, 60).empty());

  hc::TriggerDetector on(first_two(), tmpl, relative_config(), 10.0);
  // 60 frames per repetition, of which the 20 after each re-arm are not added: 40 < the 50 the
  // baseline needs, so the later ones fire only because it survives re-arming.
  std::vector<double> delays;
  EXPECT_EQ(scaled_session(on, 8, 1.4, 60, &delays), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  // A relatively accepted candidate waits relative_confirm_s (0.5 s), not confirm_s (0.2 s).
  for (double d : delays) EXPECT_NEAR(d, 0.5, 1e-9);
  hc::TriggerConfig quick = relative_config();
  quick.relative_confirm_s = 0.0;
  hc::TriggerDetector on_quick(first_two(), tmpl, quick, 10.0);
  delays.clear();
  EXPECT_EQ(scaled_session(on_quick, 8, 1.4, 60, &delays).size(), 8u);
  for (double d : delays) EXPECT_NEAR(d, 0.2, 1e-9);

  // Radius 1.6 scores 2.4 >= S_max: never accepted.
  hc::TriggerDetector too_far(first_two(), tmpl, relative_config(), 10.0);
  EXPECT_TRUE(scaled_session(too_far, 8, 1.6, 60).empty());

  // Before half a window of scores is held the level stays 1. The first 20 frames (template
  // length) are not added either: a lead-in of 60 frames gives 40 + 20 = 60 >= 50 samples at the
  // end of repetition 0; a lead-in of 5 gives 5 at its end, 65 at the end of repetition 1.
  hc::TriggerDetector cold(first_two(), tmpl, relative_config(), 10.0);
  EXPECT_EQ(scaled_session(cold, 3, 1.4, 5), (std::vector<int>{1, 2}));
}

TEST(RelativeAcceptanceTest, NoGestureNeverFires) {
  // Noisy stillness at the semicircle's centre: every template sample is about 1 away, score
  // about 20 x 1 / 5 = 4, flat. With S_max = 10 the relative rule is consulted at every frame,
  // but the score never dips to rho x B = 0.5 x 4.
  hc::TriggerConfig c = relative_config();
  c.relative_max_score = 10.0;
  hc::TriggerDetector det(first_two(), semicircle(1.0, 20), c, 10.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  int fired = 0;
  for (int i = 0; i < 600; ++i) fired += det.push(0.1 * i, at(noise(rng), noise(rng))).has_value();
  EXPECT_EQ(fired, 0);
  // The level is rho x the median bin centre, hand-computed from the last score (flat stream).
  EXPECT_NEAR(det.last_score(), 4.0, 0.3);
  const double b = hc::ScoreBaseline::bin_centre(hc::ScoreBaseline::bin_of(det.last_score()));
  EXPECT_NEAR(det.last_acceptance(), std::max(1.0, 0.5 * b), 0.5 * 0.08 * b);

  // Other motion: a straight sweep through the semicircle's chord, back and forth, 20 frames each way.
  hc::TriggerDetector sweep(first_two(), semicircle(1.0, 20), relative_config(), 10.0);
  fired = 0;
  for (int i = 0; i < 600; ++i) {
    const double s = (i % 40) < 20 ? (i % 20) / 19.0 : 1.0 - (i % 20) / 19.0;
    fired += sweep.push(0.1 * i, at(-1.0 + 2.0 * s, 0.0)).has_value();
  }
  EXPECT_EQ(fired, 0);
}

TEST(RelativeAcceptanceTest, ValidationNamesTheFieldAndTheRange) {
  expect_validation_errors(relative_config(), {
      {&hc::TriggerConfig::relative_ratio, 1.0, "trigger.relative_ratio must be in [0, 1) (0 = off)"},
      {&hc::TriggerConfig::relative_ratio, -0.1, "trigger.relative_ratio must be in [0, 1) (0 = off)"},
      {&hc::TriggerConfig::relative_max_score, 1.0, "trigger.relative_max_score must be in (1, 10]"},
      {&hc::TriggerConfig::relative_window_s, 0.1, "trigger.relative_window_s must be in [0.5, 60]"},
      {&hc::TriggerConfig::relative_quantile, 0.99, "trigger.relative_quantile must be in [0.05, 0.95]"},
      {&hc::TriggerConfig::relative_confirm_s, 2.5, "trigger.relative_confirm_s must be in [0, 2]"},
  });
}

namespace {
hc::TriggerConfig expect_config() {
  hc::TriggerConfig c = relative_config();  // eps = 5, end gate limit 0.25 per sample, confirm 0.2 s
  c.relative_ratio = 0.0;
  c.expect_max_score = 1.3;
  c.expect_tolerance = 0.2;
  c.expect_cycles = 2;
  return c;
}
// scaled_session's repetition k ends at frame lead_in + 60 k + 19 (10 Hz), so every 6 s.
double rep_end(int lead_in, int k) { return 0.1 * (lead_in + 60 * k + 19); }
}  // namespace

TEST(ExpectedTimeTest, WindowsAreAtWholePeriodsAfterTheAnchor) {
  hc::TriggerConfig c = expect_config();
  c.expect_tolerance = 0.15;
  hc::TriggerDetector det(first_two(), semicircle(1.0, 20), c, 10.0);
  EXPECT_FALSE(det.in_expected_window(12.0));  // no expect() yet
  det.expect(2.0, 10.0);                         // windows [11.7, 12.3] and [13.7, 14.3]
  for (double t : {11.71, 12.0, 12.29, 13.71, 14.29}) EXPECT_TRUE(det.in_expected_window(t)) << t;
  for (double t : {10.0, 10.2, 11.69, 12.31, 13.0, 14.31, 16.0}) EXPECT_FALSE(det.in_expected_window(t)) << t;
  det.expect(2.0);  // no anchor: no window until the first firing
  EXPECT_FALSE(det.in_expected_window(12.0));
  det.expect(0.0, 10.0);  // off
  EXPECT_FALSE(det.in_expected_window(12.0));
}

TEST(ExpectedTimeTest, NearMissesFireOnlyWhereTheyAreExpected) {
  // Radius 1.3: each sample is 0.3 from the template, d = 6, score 1.2, tail cost 0.3 > 0.25:
  // rejected by the plain rule. In a window the level is 1.3: 1.2 < 1.3 and 0.3 < 1.3 x 0.25.
  const auto tmpl = semicircle(1.0, 20);
  const int lead = 30;
  hc::TriggerDetector off(first_two(), tmpl, expect_config(), 10.0);  // expect() never called
  EXPECT_TRUE(scaled_session(off, 6, 1.3, lead).empty());

  // The authored period (6 s) from the end of a virtual repetition before the session: each
  // repetition ends in a window, each firing re-anchors on its match end, so all fire; an
  // expected-time candidate waits relative_confirm_s (0.5 s), not confirm_s.
  hc::TriggerDetector on(first_two(), tmpl, expect_config(), 10.0);
  on.expect(6.0, rep_end(lead, -1));
  std::vector<double> delays;
  EXPECT_EQ(scaled_session(on, 6, 1.3, lead, &delays), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  for (double d : delays) EXPECT_NEAR(d, 0.5, 1e-9);

  // A wrong period (9 s, windows +- 0.9 s at +9 and +18 s): repetitions end at +6, +12, +18, ...
  // Only repetition 2 (at +18 = 2 periods) fires; it re-anchors, and 3 periods of 6 s later is 2
  // periods of 9 s: repetition 5.
  hc::TriggerConfig wrong_cfg = expect_config();
  wrong_cfg.expect_tolerance = 0.1;
  hc::TriggerDetector wrong(first_two(), tmpl, wrong_cfg, 10.0);
  wrong.expect(9.0, rep_end(lead, -1));
  EXPECT_EQ(scaled_session(wrong, 6, 1.3, lead), (std::vector<int>{2, 5}));
  // With one window per anchor only the first period counts: nothing fires.
  wrong_cfg.expect_cycles = 1;
  hc::TriggerDetector one(first_two(), tmpl, wrong_cfg, 10.0);
  one.expect(9.0, rep_end(lead, -1));
  EXPECT_TRUE(scaled_session(one, 6, 1.3, lead).empty());

  // Without an anchor nothing is expected before a first firing, so nothing fires.
  hc::TriggerDetector no_anchor(first_two(), tmpl, expect_config(), 10.0);
  no_anchor.expect(6.0);
  EXPECT_TRUE(scaled_session(no_anchor, 6, 1.3, lead).empty());
  // A clear repetition (radius 1) fires by the plain rule and anchors the windows: then the near
  // misses that follow at the authored period fire too.
  hc::TriggerDetector anchored(first_two(), tmpl, expect_config(), 10.0);
  anchored.expect(6.0);
  EXPECT_EQ(scaled_session(anchored, 1, 1.0, lead).size(), 1u);
  int frame = lead + 60;
  std::vector<int> fired;
  for (int k = 0; k < 3; ++k) {
    for (const auto& p : semicircle(1.3, 20))
      if (anchored.push(0.1 * frame++, at(p.x(), p.y()))) fired.push_back(k);
    for (int i = 0; i < 40; ++i)
      if (anchored.push(0.1 * frame++, at(0, -5))) fired.push_back(k);
  }
  EXPECT_EQ(fired, (std::vector<int>{0, 1, 2}));

  // Radius 1.6 scores 2.4 >= 1.3: never accepted, expected or not.
  hc::TriggerDetector far(first_two(), tmpl, expect_config(), 10.0);
  far.expect(6.0, rep_end(lead, -1));
  EXPECT_TRUE(scaled_session(far, 6, 1.6, lead).empty());
}

TEST(ExpectedTimeTest, TempoTrackingFollowsAFasterUser) {
  // Authored period 6 s, the user repeats every 5 s (20 gesture + 30 rest frames at 10 Hz). Four
  // clear repetitions (radius 1) fire by the plain rule; with gain 0.5 each moves P towards the
  // 5 s interval: 6 -> 5.5 -> 5.25 -> 5.125. Then three near misses (radius 1.3, score 1.2) end
  // 5 s after the last firing: inside [P - 0.1 P, P + 0.1 P] only if P followed the user.
  const auto session = [](double gain, double* period) {
    hc::TriggerConfig c = expect_config();
    c.expect_tolerance = 0.1;
    c.expect_cycles = 1;
    c.expect_tempo_gain = gain;
    hc::TriggerDetector det(first_two(), semicircle(1.0, 20), c, 10.0);
    det.expect(6.0);
    std::vector<int> fired;
    int frame = 0;
    for (int i = 0; i < 30; ++i) det.push(0.1 * frame++, at(0, -5));
    for (int k = 0; k < 7; ++k) {
      for (const auto& p : semicircle(k < 4 ? 1.0 : 1.3, 20))
        if (det.push(0.1 * frame++, at(p.x(), p.y()))) fired.push_back(k);
      for (int i = 0; i < 30; ++i)
        if (det.push(0.1 * frame++, at(0, -5))) fired.push_back(k);
      if (k == 3) *period = det.expected_period();
    }
    return fired;
  };
  double p_on = 0.0, p_off = 0.0;
  EXPECT_EQ(session(0.5, &p_on), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_NEAR(p_on, 5.125, 1e-6);
  EXPECT_EQ(session(0.0, &p_off), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(p_off, 6.0);

  // The period stays within [0.5, 2] x the authored one, and a firing far from a whole number of
  // periods (here 0.5 P) leaves it alone.
  hc::TriggerConfig c = expect_config();
  c.expect_tempo_gain = 1.0;
  hc::TriggerDetector det(first_two(), semicircle(1.0, 20), c, 10.0);
  det.expect(20.0);
  int frame = 0;
  for (int k = 0; k < 3; ++k) {
    for (const auto& p : semicircle(1.0, 20)) det.push(0.1 * frame++, at(p.x(), p.y()));
    for (int i = 0; i < 30; ++i) det.push(0.1 * frame++, at(0, -5));
  }
  EXPECT_DOUBLE_EQ(det.expected_period(), 20.0);  // 5 s intervals are 0.25 P: no update
  det.expect(6.0);
  for (int k = 0; k < 3; ++k) {
    for (const auto& p : semicircle(1.0, 20)) det.push(0.1 * frame++, at(p.x(), p.y()));
    for (int i = 0; i < 30; ++i) det.push(0.1 * frame++, at(0, -5));
  }
  EXPECT_DOUBLE_EQ(det.expected_period(), 5.0);  // the first firing anchors, then 6 -> 5 (gain 1)
}

TEST(ExpectedTimeTest, ValidationNamesTheFieldAndTheRange) {
  expect_validation_errors(expect_config(), {
      {&hc::TriggerConfig::expect_max_score, 1.0, "trigger.expect_max_score must be 0 (off) or in (1, 10]"},
      {&hc::TriggerConfig::expect_max_score, 11.0, "trigger.expect_max_score must be 0 (off) or in (1, 10]"},
      {&hc::TriggerConfig::expect_tolerance, 0.0, "trigger.expect_tolerance must be in (0, 0.5]"},
      {&hc::TriggerConfig::expect_tolerance, 0.6, "trigger.expect_tolerance must be in (0, 0.5]"},
      {&hc::TriggerConfig::expect_tempo_gain, -0.1, "trigger.expect_tempo_gain must be in [0, 1]"},
      {&hc::TriggerConfig::expect_tempo_gain, 1.5, "trigger.expect_tempo_gain must be in [0, 1]"},
  });
  hc::TriggerConfig c = expect_config();
  c.expect_cycles = 0;
  const auto st = hc::validate(c);
  EXPECT_EQ(st ? std::string() : st.error().message, "trigger.expect_cycles must be in [1, 10]");
}

TEST(ExpectedTimeTest, GhostArModelRecoversTriggersAtAStrictThreshold) {
  // The collaboration model arms each trigger with its authored delay (from activation, or from
  // the preceding Synchronize group's start when watched ahead). At a = 0.4, below the plateau of
  // the generated takes (README: 0.6-1.0 detect all), the plain rule misses some gestures; the
  // expected-time level recovers them without false detections.
  hc::GeneratorConfig g;
  g.users = 2;
  g.seed = 1001;
  hc::ModelConfig strict;
  strict.trigger.a = 0.4;
  hc::ModelConfig with = strict;
  with.trigger.expect_max_score = 1.3;
  with.trigger.expect_tolerance = 0.2;
  const auto f_off = run(g, strict), f_on = run(g, with);
  // 144 triggers: 138 -> 141 detected.
  EXPECT_LT(f_off.detected_pct, 97.0);
  EXPECT_GE(f_on.detected_pct, f_off.detected_pct + 2.0);
  EXPECT_GE(f_on.within_pct, f_off.within_pct);
  EXPECT_LE(f_on.progress_pct, f_off.progress_pct);
}

TEST(LearnedTailTest, EndGateLimitFollowsHowTheAuthoredRepetitionsEnd) {
  // A and B differ only in their last sample ((4, 0) vs (4, 1)); with 5 samples the 20 % tail is
  // that sample, so each matched against the other has tail cost 1. Default limit: eps / n = 0.5.
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}}, b{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 1}};
  hc::TriggerConfig c = exact_config();  // eps = 0.5 x 5 = 2.5
  c.tail_fraction = 0.2;
  // Stream ending at (4, -0.8): against A d = 0.8 (score 0.32), tail 0.8; against B d = 1.8
  // (score 0.72), tail 1.8. Both are gated at 0.5; with F = 1.2 A's limit is 1.2 and it fires.
  const std::vector<hc::Vec9> s{at(10, 10), at(0, 0), at(1, 0), at(2, 0), at(3, 0), at(4, -0.8), at(10, 10)};
  const auto fires = [&](double f) {
    hc::TriggerConfig cf = c;
    cf.tail_from_templates = f;
    hc::TriggerDetector det(first_two(), std::vector<std::vector<hc::Vec2>>{a, b}, cf, 10.0);
    int n = 0;
    for (std::size_t i = 0; i < s.size(); ++i) n += det.push(0.1 * static_cast<double>(i), s[i]).has_value();
    return std::make_pair(n, det.tail_limit(0));
  };
  EXPECT_EQ(fires(0.0), std::make_pair(0, 0.5));
  EXPECT_EQ(fires(0.7), std::make_pair(0, 0.7));  // 0.7 < 0.8: still gated
  const auto on = fires(1.2);
  EXPECT_EQ(on.first, 1);
  EXPECT_NEAR(on.second, 1.2, 1e-12);
  EXPECT_FALSE(static_cast<bool>(hc::validate([] { hc::TriggerConfig x; x.tail_from_templates = 11; return x; }())));
}

TEST(VerifyTest, NormalisationOfATinyCurveIsHandComputed) {
  // Square (0,0), (2,0), (2,2), (0,2): mean (1, 1), every point sqrt(2) from it, radius sqrt(2).
  const std::vector<hc::Vec2> sq{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto sc = hc::curve_scale(sq.data(), sq.size());
  EXPECT_NEAR(sc.mean.x(), 1.0, 1e-12);
  EXPECT_NEAR(sc.mean.y(), 1.0, 1e-12);
  EXPECT_NEAR(sc.radius, std::sqrt(2.0), 1e-12);
  const auto u = hc::normalised_curve(sq);
  const double h = 1.0 / std::sqrt(2.0);
  const std::vector<hc::Vec2> want{{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (std::size_t i = 0; i < u.size(); ++i) EXPECT_NEAR((u[i] - want[i]).norm(), 0.0, 1e-12) << i;

  // The same square at half size, moved by (5, -3): normalised away, cost 0.
  std::vector<hc::Vec2> small;
  for (const auto& p : sq) small.push_back(0.5 * p + hc::Vec2(5, -3));
  EXPECT_NEAR(hc::verify_match(small.data(), small.size(), u, sc.radius, 2.0, 0.25).cost, 0.0, 1e-12);
  // At a tenth of the size the ratio 0.1 is clamped to 1/2: the stretch becomes 0.2 u. Aligned
  // point by point each cost is |0.2 u_i - u_i| = 0.8 (any other alignment costs more: 1.02 to a
  // neighbour, 1.2 to the opposite corner), so the mean is 0.8; the 25 % tail is the last sample, 0.8.
  std::vector<hc::Vec2> tiny;
  for (const auto& p : sq) tiny.push_back(0.1 * p);
  const auto c = hc::verify_match(tiny.data(), tiny.size(), u, sc.radius, 2.0, 0.25);
  EXPECT_NEAR(c.cost, 0.8, 1e-12);
  EXPECT_NEAR(c.tail, 0.8, 1e-12);
  // A gain of 10 allows it: cost 0.
  EXPECT_NEAR(hc::verify_match(tiny.data(), tiny.size(), u, sc.radius, 10.0, 0.25).cost, 0.0, 1e-12);
}

TEST(VerifyTest, DtwWithTailHasTheTwoRowDistance) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<hc::Vec2> s(5 + rep % 7), t(4 + rep % 5);
    for (auto& p : s) p = hc::Vec2(u(rng), u(rng));
    for (auto& p : t) p = hc::Vec2(u(rng), u(rng));
    double tail = -1.0;
    EXPECT_NEAR(hc::dtw_distance_tail(s.data(), s.size(), t.data(), t.size(), t.size() - 1, &tail), hc::dtw_distance(s, t), 1e-12);
    // The path ends in the last cell, so a tail of the last template sample has a mean cost > 0.
    EXPECT_GT(tail, 0.0);
    EXPECT_NEAR(hc::dtw_distance_tail(s.data(), s.size(), t.data(), t.size(), t.size(), &tail), hc::dtw_distance(s, t), 1e-12);
    EXPECT_EQ(tail, 0.0);  // no tail
  }
}

namespace {
hc::TriggerConfig verify_config(double s_max) {
  hc::TriggerConfig c = drift_config();  // eps = 5 for the 20-sample semicircle, confirm 0.2 s
  c.tail_fraction = 0.2;
  c.verify_max_score = s_max;
  c.verify_a = 0.3;
  c.verify_max_gain = 2.0;
  return c;
}
// Repetitions at half the template's size, centred 0.3 above it: (0.5 cos, 0.3 + 0.5 sin).
std::vector<int> small_offset_session(hc::TriggerDetector& det, double* min_score = nullptr) {
  std::vector<int> fired;
  int frame = 0;
  double lo = hc::kInf;
  const auto push = [&](const hc::Vec2& p, int rep) {
    if (det.push(0.1 * frame++, at(p.x(), p.y()))) fired.push_back(rep);
    lo = std::min(lo, det.last_score());
  };
  for (int i = 0; i < 10; ++i) push({0, -5}, -1);
  for (int k = 0; k < 6; ++k) {
    for (const auto& p : semicircle(1.0, 20)) push(0.5 * p + hc::Vec2(0, 0.3), k);
    for (int i = 0; i < 10; ++i) push({0, -5}, k);
  }
  if (min_score) *min_score = lo;
  return fired;
}
}  // namespace

TEST(VerifyTest, SmallOffsetRepetitionFiresOnlyWithTheVerification) {
  const auto tmpl = semicircle(1.0, 20);
  // Plain SPRING: every repetition scores between 1 and 3 (never below threshold): no firing.
  hc::TriggerDetector off(first_two(), tmpl, verify_config(0.0), 10.0);
  double lo = 0.0;
  EXPECT_TRUE(small_offset_session(off, &lo).empty());
  EXPECT_GE(lo, 1.0);
  EXPECT_LT(lo, 3.0);
  EXPECT_EQ(off.verify_count(), 0u);
  // With the second chance (S = 3) each repetition's minimum is checked once; normalised, the
  // matched stretch is the template itself (cost 0 <= 0.3) and all six fire, 0.2 s after the end.
  hc::TriggerDetector on(first_two(), tmpl, verify_config(3.0), 10.0);
  EXPECT_EQ(small_offset_session(on), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(on.verify_count(), 6u);
  EXPECT_LT(on.last_verify().cost, 0.05);
  // A minimum above S is not verified at all.
  hc::TriggerDetector above(first_two(), tmpl, verify_config(lo * 0.99 > 1.0 ? lo * 0.99 : 1.001), 10.0);
  EXPECT_TRUE(small_offset_session(above).empty());
  EXPECT_EQ(above.verify_count(), 0u);
}

TEST(VerifyTest, IdleMotionAtTheTemplatesStartIsRejected) {
  // Noise (SD 0.05) at the semicircle's start (1, 0): plain score about 25.5 / 5 = 5.1, so with
  // S = 10 its minima are checked, but the stretch's radius (about 0.05-0.1 vs the template's
  // 0.9) is amplified at most 2x: it stays a small blob, far from the normalised template.
  const auto idle = [](double gain, double wiggle) {
    hc::TriggerConfig c = verify_config(10.0);
    c.verify_max_gain = gain;
    hc::TriggerDetector det(first_two(), semicircle(1.0, 20), c, 10.0);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, wiggle > 0.0 ? 0.005 : 0.05);
    const auto tiny = semicircle(wiggle, 20);
    int fired = 0;
    for (int i = 0; i < 600; ++i) {
      // With a wiggle: every 40 frames the template's shape at wiggle x its size, from (1, 0).
      const hc::Vec2 p = wiggle > 0.0 && i % 40 < 20 ? hc::Vec2(tiny[i % 40] + hc::Vec2(1.0 - wiggle, 0.0)) : hc::Vec2(1.0, 0.0);
      fired += det.push(0.1 * i, at(p.x() + noise(rng), p.y() + noise(rng))).has_value();
    }
    return std::make_pair(fired, det.verify_count());
  };
  const auto noise = idle(2.0, 0.0);
  EXPECT_EQ(noise.first, 0);
  EXPECT_GT(noise.second, 5u);
  // A tremor shaped like the gesture at a tenth of its size (the clamp's effect on such a curve
  // is hand-computed above: cost 0.8 at g = 2, 0 at g = 10): checked and rejected too.
  const auto tremor = idle(2.0, 0.1);
  EXPECT_EQ(tremor.first, 0);
  EXPECT_GT(tremor.second, 5u);
}

TEST(VerifyTest, ValidationNamesTheFieldAndTheRange) {
  EXPECT_TRUE(static_cast<bool>(hc::validate(verify_config(0.0))));  // off
  expect_validation_errors(verify_config(2.0), {
      {&hc::TriggerConfig::verify_max_score, 1.0, "trigger.verify_max_score must be 0 (off) or in (1, 10]"},
      {&hc::TriggerConfig::verify_max_score, -1.0, "trigger.verify_max_score must be 0 (off) or in (1, 10]"},
      {&hc::TriggerConfig::verify_max_score, 10.5, "trigger.verify_max_score must be 0 (off) or in (1, 10]"},
      {&hc::TriggerConfig::verify_a, 0.0, "trigger.verify_a must be in (0, 10]"},
      {&hc::TriggerConfig::verify_a, 11.0, "trigger.verify_a must be in (0, 10]"},
      {&hc::TriggerConfig::verify_max_gain, 0.9, "trigger.verify_max_gain must be in [1, 10]"},
      {&hc::TriggerConfig::verify_max_gain, 10.5, "trigger.verify_max_gain must be in [1, 10]"},
      {&hc::TriggerConfig::verify_confirm_s, 2.5, "trigger.verify_confirm_s must be in [0, 2]"},
  });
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
  c.rearm_overlap = 0.95;
  const auto st = hc::validate(c);
  EXPECT_EQ(st ? std::string() : st.error().message, "trigger.rearm_overlap must be in [0, 0.9]");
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
