// Acceptance beyond the plain threshold: the score baseline and relative acceptance,
// expected-time acceptance, the learned end gate and the second-chance verification.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/score_baseline.hpp"
#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using namespace hrc::collaboration::trigger_fixtures;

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
