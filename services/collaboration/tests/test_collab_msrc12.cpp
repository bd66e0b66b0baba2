// Smoke test on the real MSRC-12 head+hands data (skipped if the shared data is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

#include "core/dtw.hpp"
#include "core/msrc12.hpp"
#include "core/msrc12_library.hpp"

namespace hc = hrc::collaboration;

namespace {
std::filesystem::path msrc12_dir() { return std::filesystem::path(HRC_SHARED_DATA_DIR) / "msrc12-head-hands"; }
// The real data, loaded once for the tests that use it; nullptr if it is absent.
const hc::Result<std::vector<hc::Msrc12Sequence>>* msrc12_data() {
  static const auto data = std::filesystem::exists(msrc12_dir() / "sequences.csv")
                               ? std::optional(hc::load_msrc12(msrc12_dir()))
                               : std::nullopt;
  return data ? &*data : nullptr;
}
}  // namespace

TEST(Msrc12Test, SmokeOnePersonOneGesture) {
  const auto* seqs = msrc12_data();
  if (!seqs) GTEST_SKIP() << "no data at " << msrc12_dir();
  ASSERT_TRUE(*seqs) << seqs->error().message;
  EXPECT_GT((*seqs)->size(), 400u);
  const hc::Msrc12Sequence* a = nullptr;
  const hc::Msrc12Sequence* b = nullptr;
  for (const auto& s : **seqs) {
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

TEST(Msrc12Test, FiringsAreMatchedWithinTheWindowAndCountedAsThePaperDoes) {
  // APs 10, 13, 16. Firings: 8.6 (1.4 s early), 13.2, 13.4 (a second one near 13), 17.1 (1.1 s late).
  hc::Msrc12PairResult r;
  hc::match_msrc12_detections({8.6, 13.2, 13.4, 17.1}, {10.0, 13.0, 16.0}, 1.0, r);
  // Within 1 s, one to one: only 13.2 matches; the other three are false detections.
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.false_detections, 3u);
  ASSERT_EQ(r.errors_s.size(), 1u);
  EXPECT_NEAR(r.errors_s[0], 0.2, 1e-9);
  EXPECT_EQ(r.missed_aps, (std::vector<double>{10.0, 16.0}));
  ASSERT_EQ(r.missed_nearest_firing_s.size(), 2u);
  EXPECT_NEAR(r.missed_nearest_firing_s[0], -1.4, 1e-9);
  EXPECT_NEAR(r.missed_nearest_firing_s[1], 1.1, 1e-9);
  // The paper's counting: intervals (8.5, 11.5], (11.5, 14.5], (14.5, 17.5]; first firing in each.
  EXPECT_EQ(r.interval_detected, 3u);
  ASSERT_EQ(r.interval_errors_s.size(), 3u);
  EXPECT_NEAR(r.interval_errors_s[0], 1.4, 1e-9);
  EXPECT_NEAR(r.interval_errors_s[1], 0.2, 1e-9);
  EXPECT_NEAR(r.interval_errors_s[2], 1.1, 1e-9);
  // No firing at all: nothing is detected either way.
  hc::Msrc12PairResult none;
  hc::match_msrc12_detections({}, {10.0, 13.0}, 1.0, none);
  EXPECT_EQ(none.matched + none.interval_detected + none.false_detections, 0u);
  EXPECT_EQ(none.missed_aps.size(), 2u);
}

TEST(Msrc12Test, FusionAddsTheOtherDetectorsFiringsThatAreNotTheSameOnes) {
  // APs 1, 3, 5, 7. The positions detector fires at 1.0 and 3.0 (and misses 5 and 7); the other
  // at 1.3 (the same firing as 1.0: within 0.5 s), 5.1 and 9.0 (more than 1 s from every AP).
  hc::Msrc12PairResult base;
  base.action_point_times = {1.0, 3.0, 5.0, 7.0};
  base.action_points = 4;
  base.update_seconds = 0.25;
  base.detections = {1.0, 3.0};
  base.detection_scores = {0.5, 0.6};
  hc::match_msrc12_detections(base.detections, base.action_point_times, 1.0, base);
  base.missed_min_score = {1.5, 2.5};  // of the misses 5 and 7
  base.missed_gate_tail = {3, 4};
  base.missed_gate_short = {0, 1};
  base.missed_gate_long = {0, 0};
  base.progress_errors = {0.1};
  hc::Msrc12PairResult extra;
  extra.detections = {1.3, 5.1, 9.0};
  extra.detection_scores = {0.7, 0.8, 0.9};
  extra.update_seconds = 0.5;
  const auto r = hc::fuse_msrc12_results(base, extra, 0.5, 1.0);
  EXPECT_EQ(r.detections, (std::vector<double>{1.0, 3.0, 5.1, 9.0}));
  EXPECT_EQ(r.detection_scores, (std::vector<double>{0.5, 0.6, 0.8, 0.9}));
  EXPECT_EQ(r.matched, 3u);
  EXPECT_EQ(r.false_detections, 1u);
  EXPECT_EQ(r.false_firings, (std::vector<double>{9.0}));
  EXPECT_EQ(r.missed_aps, (std::vector<double>{7.0}));
  // The miss that remains keeps the positions detector's diagnostics.
  EXPECT_EQ(r.missed_min_score, (std::vector<double>{2.5}));
  EXPECT_EQ(r.missed_gate_tail, (std::vector<int>{4}));
  EXPECT_EQ(r.missed_gate_short, (std::vector<int>{1}));
  EXPECT_EQ(r.progress_errors, base.progress_errors);
  EXPECT_DOUBLE_EQ(r.update_seconds, 0.75);
  // With a merge window of 0.2 s, 1.3 is a separate firing.
  const auto narrow = hc::fuse_msrc12_results(base, extra, 0.2, 1.0);
  EXPECT_EQ(narrow.detections, (std::vector<double>{1.0, 1.3, 3.0, 5.1, 9.0}));
  EXPECT_EQ(narrow.false_detections, 2u);  // 1.3 is a second firing for AP 1
  // Both must fire: only 1.0 has a firing of the other within 0.5 s.
  const auto both = hc::fuse_msrc12_results(base, extra, 0.5, 1.0, true);
  EXPECT_EQ(both.detections, (std::vector<double>{1.0}));
  EXPECT_EQ(both.matched, 1u);
  EXPECT_EQ(both.missed_aps, (std::vector<double>{3.0, 5.0, 7.0}));
  EXPECT_TRUE(std::isnan(both.missed_min_score[0]));  // 3.0 was not a miss of base
  EXPECT_EQ(both.missed_min_score[1], 1.5);
}

TEST(Msrc12Test, OffsetMissesAreConfidentUnmatchedFiringsOneToTwoWindowsAway) {
  // APs 10, 14, 18, 22, 26. Firings 10.2, 12.7 (AP 14 missed: 1.3 s early), 18.1, 23.6 (AP 22
  // missed: 1.6 s late), 28.5 (AP 26 missed: 2.5 s late, beyond 2 windows).
  const std::vector<double> det = {10.2, 12.7, 18.1, 23.6, 28.5};
  const auto with_scores = [&](std::vector<double> scores) {
    hc::Msrc12PairResult r;
    hc::match_msrc12_detections(det, {10.0, 14.0, 18.0, 22.0, 26.0}, 1.0, r);
    r.detections = det;
    r.detection_scores = std::move(scores);
    return r;
  };
  // Matched firings 10.2 and 18.1 score 0.4 and 0.6: median (upper of two) 0.6.
  const auto r = with_scores({0.4, 0.35, 0.6, 0.6, 0.1});
  ASSERT_EQ(r.missed_aps.size(), 3u);
  EXPECT_EQ(hc::msrc12_offset_misses(r, 1.0), 2u);   // 12.7 and 23.6; 28.5 is too far
  EXPECT_EQ(hc::msrc12_offset_misses(with_scores({0.4, 0.35, 0.6, 0.9, 0.1}), 1.0), 1u);  // 23.6 scored worse
  // Fewer than two matched firings: no reference score, nothing is counted.
  hc::Msrc12PairResult one;
  hc::match_msrc12_detections({10.2, 12.7}, {10.0, 14.0}, 1.0, one);
  one.detections = {10.2, 12.7};
  one.detection_scores = {0.4, 0.3};
  EXPECT_EQ(hc::msrc12_offset_misses(one, 1.0), 0u);
}

TEST(Msrc12Test, SubThresholdCandidatesAreLocalMinimaAwayFromFirings) {
  // 10 frames per second from t = 0; a firing at 1.0 s. Dips: 1.1 at 1.5 s (within 1 s of the
  // firing: not a candidate), 0.8 at 3.0 s (below 1: the detector's own business), 1.3 at 5.0 s,
  // a plateau of 2.5 at 8.0-8.1 s (the first of equal values), 3.5 at 11.0 s (above the maximum).
  std::vector<double> t, score;
  for (int i = 0; i <= 130; ++i) { t.push_back(0.1 * i); score.push_back(4.0); }
  score[15] = 1.1;
  score[30] = 0.8;
  score[50] = 1.3;
  score[49] = score[51] = 1.6;
  score[80] = score[81] = 2.5;
  score[110] = 3.5;
  score[120] = std::numeric_limits<double>::quiet_NaN();
  const auto c = hc::msrc12_candidates(t, score, {1.0}, 1.0, 1.0, 3.0, 3);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0].t, 5.0);
  EXPECT_DOUBLE_EQ(c[0].score, 1.3);
  EXPECT_DOUBLE_EQ(c[1].t, 8.0);
  // A dip with a lower one within half frames is not a minimum.
  score[52] = 1.2;
  const auto c2 = hc::msrc12_candidates(t, score, {1.0}, 1.0, 1.0, 3.0, 3);
  ASSERT_EQ(c2.size(), 2u);
  EXPECT_DOUBLE_EQ(c2[0].t, 5.2);
}

TEST(Msrc12Test, AcceptingCandidatesAddsTheirFiringsAndCountsTheCost) {
  // APs 10, 14, 18; the detector fired at 10.1 only. Candidates at 13.8 (score 1.4), 14.3 (1.2,
  // within 1 s of the added 13.8: dropped), 16.0 (2.5), 18.2 (1.9).
  const std::vector<double> aps = {10.0, 14.0, 18.0};
  const std::vector<hc::Msrc12Candidate> c = {{13.8, 1.4}, {14.3, 1.2}, {16.0, 2.5}, {18.2, 1.9}};
  const auto none = hc::msrc12_accept_candidates({10.1}, c, aps, 1.0, 1.0);
  EXPECT_EQ(none.detected, 1u);
  EXPECT_EQ(none.false_detections, 0u);
  const auto below2 = hc::msrc12_accept_candidates({10.1}, c, aps, 2.0, 1.0);
  EXPECT_EQ(below2.detected, 3u);  // 10.1, 13.8, 18.2
  EXPECT_EQ(below2.false_detections, 0u);
  const auto below3 = hc::msrc12_accept_candidates({10.1}, c, aps, 3.0, 1.0);
  EXPECT_EQ(below3.detected, 3u);
  EXPECT_EQ(below3.false_detections, 1u);  // 16.0
  // Only 14.3 qualifies below 1.3, and it is 0.3 s from AP 14.
  const auto below13 = hc::msrc12_accept_candidates({10.1}, c, aps, 1.3, 1.0);
  EXPECT_EQ(below13.detected, 2u);
  EXPECT_EQ(below13.false_detections, 0u);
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
  const auto* seqs = msrc12_data();
  if (!seqs) GTEST_SKIP() << "no data at " << msrc12_dir();
  ASSERT_TRUE(*seqs);
  const auto& s = (*seqs)->front();
  hc::Msrc12Protocol p;
  p.templates = 3;  // authored: APs 1..3 (and the cycles 1-2, 2-3); acted: APs 4.. only
  auto r = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->action_points, s.action_points.size() - 4);
  for (double t : r->detections) EXPECT_GT(t, s.action_points[3]);
  // Acting after AP 5 instead: the same acted repetitions as with 5 templates.
  p.within_act_after = 5;
  auto later = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(later) << later.error().message;
  EXPECT_EQ(later->action_points, s.action_points.size() - 6);
  for (double t : later->detections) EXPECT_GT(t, s.action_points[5]);
  p.within_act_after = 0;
  p.templates = 5;
  auto five = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(five);
  EXPECT_EQ(five->action_points, later->action_points);
}

namespace {
/// The identity, counting how often it is applied.
struct CountingMap : hc::FeatureMap {
  mutable int calls{0};
  hc::MotionClip apply(const hc::MotionClip& c) const override {
    ++calls;
    return c;
  }
};
}  // namespace

TEST(Msrc12Test, TriggerMapIsChosenPerPersonAndFusingADetectorWithItselfChangesNothing) {
  const auto* seqs = msrc12_data();
  if (!seqs) GTEST_SKIP() << "no data at " << msrc12_dir();
  ASSERT_TRUE(*seqs);
  const auto& s = (*seqs)->front();
  const auto other = std::find_if((*seqs)->begin(), (*seqs)->end(), [&](const auto& x) { return x.person != s.person; });
  ASSERT_NE(other, (*seqs)->end());
  hc::Msrc12Protocol p;
  p.templates = 3;
  p.centre_tau_s = 3.0;
  const auto positions = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(positions) << positions.error().message;
  ASSERT_GT(positions->detections.size(), 2u);

  auto all = std::make_shared<CountingMap>(), own = std::make_shared<CountingMap>();
  p.trigger_map = all;
  p.trigger_map_by_person[s.person] = own;  // e.g. trained without s.person (cross-fitting)
  const auto mapped = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(mapped);
  EXPECT_EQ(own->calls, 2);  // the authored and the acted clip
  EXPECT_EQ(all->calls, 0);
  EXPECT_EQ(mapped->detections, positions->detections);  // the identity changes nothing
  ASSERT_TRUE(hc::evaluate_msrc12_within(*other, p));
  EXPECT_EQ(all->calls, 2);  // a person without an own map gets trigger_map
  auto seq_map = std::make_shared<CountingMap>();
  p.trigger_map_by_sequence[s.id] = seq_map;  // e.g. adapted to this sequence's authored repetitions
  ASSERT_TRUE(hc::evaluate_msrc12_within(s, p));
  EXPECT_EQ(seq_map->calls, 2);  // before the person's map
  EXPECT_EQ(own->calls, 2);
  ASSERT_TRUE(hc::evaluate_msrc12_within(*other, p));
  EXPECT_EQ(all->calls, 4);  // another sequence: as before
  p.trigger_map_by_sequence.clear();

  p.trigger_map_by_person.clear();
  p.trigger_fusion = true;
  const auto fused = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(fused);
  EXPECT_EQ(fused->detections, positions->detections);  // every second firing is the same firing
  EXPECT_EQ(fused->matched, positions->matched);
  EXPECT_EQ(fused->progress_errors, positions->progress_errors);
  EXPECT_GT(fused->update_seconds, positions->update_seconds);  // two detectors ran
  // The second detector's strictness: a looser one adds firings, a very strict one none.
  p.fusion_extra_a_factor = 2.0;
  const auto looser = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(looser);
  EXPECT_GT(looser->detections.size(), positions->detections.size());
  p.fusion_extra_a_factor = 0.01;
  const auto strict = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(strict);
  EXPECT_EQ(strict->detections, positions->detections);
}

TEST(Msrc12Test, AuthoredPartEndsAtTheLastAuthoredActionPoint) {
  hc::Msrc12Sequence s{"S", 3, "p", {}, {1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0}};
  for (int i = 0; i <= 80; ++i) s.clip.frames.push_back({0.1 * i, hc::Vec9::Constant(i)});
  hc::Msrc12Protocol p;
  p.templates = 3;  // repetitions ending at APs 1, 2, 3
  auto part = hc::msrc12_authored_part(s, p, true);
  EXPECT_EQ(part.id, "S");
  EXPECT_EQ(part.gesture, 3);
  EXPECT_EQ(part.action_points, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  ASSERT_FALSE(part.clip.frames.empty());
  EXPECT_NEAR(part.clip.frames.back().t, 4.0, 1e-9);  // up to and including AP 3
  EXPECT_EQ(part.clip.frames.size(), 41u);
  p.within_act_after = 5;  // within: acting starts after AP 5, so the user has performed up to it
  EXPECT_EQ(hc::msrc12_authored_part(s, p, true).action_points.size(), 6u);
  EXPECT_EQ(hc::msrc12_authored_part(s, p, false).action_points.size(), 4u);  // cross ignores it
  p.templates = 7;  // more repetitions than the sequence has: nothing is authored
  EXPECT_TRUE(hc::msrc12_authored_part(s, p, false).action_points.empty());
  EXPECT_TRUE(hc::msrc12_authored_part(s, p, false).clip.frames.empty());
}

TEST(Msrc12Test, TemplateLeadFiresEarlier) {
  // Templates that end 0.2 s before their action points make the detector fire earlier: the mean
  // signed offset (firing - nearest AP, matched firings) of the first 30 sequences drops
  // (default protocol, confirm 0.1 s).
  const auto* seqs = msrc12_data();
  if (!seqs) GTEST_SKIP() << "no data at " << msrc12_dir();
  ASSERT_TRUE(*seqs);
  const auto mean_offset = [&](double lead) {
    hc::Msrc12Protocol p;
    p.templates = 3;
    p.centre_tau_s = 3.0;
    p.template_lead_s = lead;
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < 30 && i < (*seqs)->size(); ++i) {
      auto r = hc::evaluate_msrc12_within((**seqs)[i], p);
      if (!r) continue;
      const auto& aps = (**seqs)[i].action_points;
      for (double t : r->detections) {
        double best = 1e9;
        for (double ap : aps)
          if (std::abs(t - ap) < std::abs(best)) best = t - ap;
        if (std::abs(best) <= p.window_s) { sum += best; ++n; }
      }
    }
    EXPECT_GT(n, 100);
    return n ? sum / n : 0.0;
  };
  const double plain = mean_offset(0.0), lead = mean_offset(0.2);
  EXPECT_LT(lead, plain - 0.07) << plain << " " << lead;  // measured: -0.044 -> -0.147 s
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

namespace {
// n frames, dt apart, frame i = f(i) in every coordinate or per coordinate.
hc::MotionClip clip_of(int n, double dt, const std::function<hc::Vec9(int)>& f) {
  hc::MotionClip c;
  c.rate_hz = 1.0 / dt;
  for (int i = 0; i < n; ++i) {
    hc::MotionFrame fr;
    fr.t = dt * i;
    fr.v = f(i);
    c.frames.push_back(fr);
  }
  return c;
}
}  // namespace

TEST(Msrc12Test, AnAuthoredRepetitionsMotionStartsAfterTheRestBeforeIt) {
  // 30 Hz, coordinate 0: still at 0 (frames 0-59), a false start at 0.3 (60-69), still at 0
  // (70-129), a ramp to 1 in steps of 1/30 (130-159), held at 1 (160-174). One template from AP 0
  // (t 0) to AP 1 (frame 174): extent 1, so with share 0.12 a window of 30 frames (1 s) is still
  // when they lie within 0.12 of its last frame. Back from the end, the last still window ends at
  // frame 132 (0.1; frames 102-131 are 0-0.067): the motion part starts at 102, after the false start.
  const auto profile = [](int i) {
    hc::Vec9 v = hc::Vec9::Zero();
    if (i >= 60 && i < 70) v[0] = 0.3;
    if (i >= 130) v[0] = std::min(1.0, (i - 129) / 30.0);
    return v;
  };
  const hc::MotionClip clip = clip_of(175, 1.0 / 30.0, profile);
  const std::vector<double> ap{0.0, 174.0 / 30.0};
  hc::Msrc12Protocol p;
  p.template_fraction = 1.0;
  auto ranges = hc::msrc12_template_ranges(clip, ap, p);
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_EQ(ranges[0].begin, 0u);
  EXPECT_EQ(ranges[0].end, 175u);
  EXPECT_EQ(ranges[0].motion_begin, 0u);  // off: the whole range
  p.template_still_share = 0.12;
  p.template_still_keep_s = 1.0;
  ranges = hc::msrc12_template_ranges(clip, ap, p);
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_EQ(ranges[0].begin, 0u);  // the template itself is unchanged
  EXPECT_EQ(ranges[0].motion_begin, 102u);
  // A repetition that moves all along (1/174 per frame: 0.17 per second) has no rest to drop.
  const hc::MotionClip moving = clip_of(175, 1.0 / 30.0, [](int i) { return hc::Vec9::Constant(i / 174.0); });
  ranges = hc::msrc12_template_ranges(moving, ap, p);
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_EQ(ranges[0].motion_begin, 0u);
}

TEST(Msrc12Test, NormaliseScalesTheDeviationByTheCausalRmsAmplitude) {
  // The step clip of HighpassSubtracts...: EMA weight 1/2 per frame, mean 0, 0.5, 0.75, 0.875, deviation
  // 0, 0.5, 0.25, 0.125 (every coordinate, so the mean square over the 9 is the square). The mean
  // square starts at reference^2 = 0.25: 0.25, 0.25, (0.25 + 0.0625) / 2 = 0.15625, (0.15625 +
  // 0.015625) / 2 = 0.0859375; gain = 0.5 / max(sqrt(.), 0.1).
  const double tau = 2.0;
  const auto c = clip_of(4, tau * std::log(2.0), [](int i) { return hc::Vec9::Constant(i == 0 ? 0.0 : 1.0); });
  const auto n = hc::normalised(c, tau, 0.1, true, 0.5);
  ASSERT_TRUE(n) << n.error().message;
  const double mean[] = {0.0, 0.5, 0.75, 0.875};
  const double expected[] = {0.0, 0.5, 0.25 * 0.5 / std::sqrt(0.15625), 0.125 * 0.5 / std::sqrt(0.0859375)};
  const auto kept = hc::normalised(c, tau, 0.1, false, 0.5);  // centre off: the moving mean is added back
  ASSERT_TRUE(kept);
  for (std::size_t i = 0; i < 4; ++i)
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(n->frames[i].v(k), expected[i], 1e-12) << i << "," << k;
      EXPECT_NEAR(kept->frames[i].v(k), mean[i] + expected[i], 1e-12) << i << "," << k;
    }
  EXPECT_DOUBLE_EQ(n->frames[2].t, c.frames[2].t);
}

TEST(Msrc12Test, NormaliseMakesASmallerOffsetRepetitionLookTheSame) {
  // A 1 Hz motion of 0.2 m amplitude (a different phase per coordinate) and the same motion at half the
  // amplitude, 0.3 m away: after settling (8 tau) the centred normalised curves agree.
  const double tau = 1.0, dt = 1.0 / 30.0;
  const auto motion = [dt](int i) {
    const double pi = std::acos(-1.0);
    hc::Vec9 v;
    for (int k = 0; k < 9; ++k) v(k) = 0.2 * std::sin(2.0 * pi * dt * i + 0.7 * k);
    return v;
  };
  const auto orig = clip_of(600, dt, motion);
  const auto small = clip_of(600, dt, [&](int i) { return hc::Vec9((0.5 * motion(i)).array() + 0.3); });
  const auto a = hc::normalised(orig, tau, 0.02, true, 0.15);
  const auto b = hc::normalised(small, tau, 0.02, true, 0.15);
  ASSERT_TRUE(a && b);
  double worst = 0.0, raw = 0.0;
  for (std::size_t i = 240; i < 600; ++i) {
    worst = std::max(worst, (a->frames[i].v - b->frames[i].v).cwiseAbs().maxCoeff());
    raw = std::max(raw, (orig.frames[i].v - small.frames[i].v).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 0.002);  // 1 % of the 0.15 m reference amplitude
  EXPECT_GT(raw, 0.3);
}

TEST(Msrc12Test, NormaliseFloorCapsTheGainOnAStillClip) {
  // 1 mm alternating noise around a fixed pose: the amplitude falls far below the 0.05 m floor, so the
  // gain settles at reference / floor = 3 and the noise becomes 3 mm, not 0.15 m.
  const double tau = 1.0, dt = 1.0 / 30.0;
  const auto still = clip_of(300, dt, [](int i) { return hc::Vec9::Constant(0.4 + (i % 2 ? 0.001 : -0.001)); });
  const auto n = hc::normalised(still, tau, 0.05, true, 0.15);
  const auto h = hc::highpassed(still, tau);
  ASSERT_TRUE(n);
  for (std::size_t i = 200; i < 300; ++i)
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(n->frames[i].v(k), 3.0 * h.frames[i].v(k), 1e-12) << i;
  EXPECT_LT(n->frames[299].v.cwiseAbs().maxCoeff(), 0.0031);
}

TEST(Msrc12Test, NormaliseRejectsBadParameters) {
  const auto c = clip_of(3, 0.1, [](int) { return hc::Vec9::Zero(); });
  struct Case { double tau, floor, ref; const char* field; };
  for (const auto& x : {Case{0.0, 0.05, 0.15, "tau_s"}, Case{-1.0, 0.05, 0.15, "tau_s"}, Case{1.0, 0.0, 0.15, "floor_m"},
                        Case{1.0, std::nan(""), 0.15, "floor_m"}, Case{1.0, 0.05, 0.0, "reference_m"}}) {
    const auto n = hc::normalised(c, x.tau, x.floor, true, x.ref);
    ASSERT_FALSE(n) << x.field;
    EXPECT_EQ(n.error().code, hc::ErrorCode::InvalidArgument);
    EXPECT_NE(n.error().message.find(x.field), std::string::npos) << n.error().message;
  }
}

namespace {
hc::Vec9 xy(double x, double y) {
  hc::Vec9 v = hc::Vec9::Zero();
  v(0) = x;
  v(1) = y;
  return v;
}
hc::Msrc12LibraryEntry entry(const char* person, int gesture, std::vector<std::pair<double, double>> pts,
                             const char* sequence = "") {
  hc::Msrc12LibraryEntry e{person, gesture, {}, sequence};
  for (auto [x, y] : pts) e.frames.push_back(xy(x, y));
  return e;
}
}  // namespace

TEST(Msrc12LibraryTest, NearestRepetitionsOfOtherPersonsOfTheSameGesture) {
  // Own template (0,0) (1,0) (2,0); distance = DTW / (|c| + |own|), by hand:
  // B1 shifted by 0.1: 0.3 / 6 = 0.05; B2 shifted by 1: 3 / 6 = 0.5 (B keeps B1);
  // E (0,0) (2,0): (1,0) costs 1 either way, 1 / 5 = 0.2; C shifted by 0.5: 1.5 / 6 = 0.25;
  // A is the author's person and D another gesture: never offered, though both are exact copies.
  hc::Msrc12Library lib;
  lib.entries = {entry("A", 1, {{0, 0}, {1, 0}, {2, 0}}),       entry("C", 1, {{0, 0.5}, {1, 0.5}, {2, 0.5}}),
                 entry("B", 1, {{0, 1}, {1, 1}, {2, 1}}),       entry("D", 2, {{0, 0}, {1, 0}, {2, 0}}),
                 entry("B", 1, {{0, 0.1}, {1, 0.1}, {2, 0.1}}), entry("E", 1, {{0, 0}, {2, 0}})};
  hc::PcaProjection proj;  // keeps the first two coordinates
  proj.p(0, 0) = proj.p(1, 1) = 1.0;
  const std::vector<std::vector<hc::Vec2>> own{{{0, 0}, {1, 0}, {2, 0}}};
  const auto two = hc::nearest_library_curves(lib, 1, "A", proj, own, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NEAR(two[0][0].y(), 0.1, 1e-12);  // B1
  EXPECT_EQ(two[1].size(), 2u);            // E
  const auto all = hc::nearest_library_curves(lib, 1, "A", proj, own, 10);
  ASSERT_EQ(all.size(), 3u);  // one per person: B, E, C
  EXPECT_NEAR(all[2][0].y(), 0.5, 1e-12);
  EXPECT_TRUE(hc::nearest_library_curves(lib, 1, "A", proj, own, 0).empty());
  EXPECT_TRUE(hc::nearest_library_curves(lib, 3, "A", proj, own, 5).empty());
}

TEST(Msrc12LibraryTest, TheUsersOtherSessionsAreTheirRepetitionsInOtherSequences) {
  // Person A authored gesture 1 in sequences A1 (the author), A2 (acted) and A3, A4 (other
  // sessions). Distances as above: A3 shifted by 0.1 (0.05), A4 by 0.5 (0.25). The author's and the
  // acted sequence's repetitions, other persons' and other gestures' are never offered.
  hc::Msrc12Library lib;
  lib.entries = {entry("A", 1, {{0, 0}, {1, 0}, {2, 0}}, "A1"),       entry("A", 1, {{0, 0}, {1, 0}, {2, 0}}, "A2"),
                 entry("A", 1, {{0, 0.5}, {1, 0.5}, {2, 0.5}}, "A4"), entry("B", 1, {{0, 0}, {1, 0}, {2, 0}}, "B1"),
                 entry("A", 2, {{0, 0}, {1, 0}, {2, 0}}, "A5"),       entry("A", 1, {{0, 0.1}, {1, 0.1}, {2, 0.1}}, "A3")};
  hc::PcaProjection proj;
  proj.p(0, 0) = proj.p(1, 1) = 1.0;
  const std::vector<std::vector<hc::Vec2>> own{{{0, 0}, {1, 0}, {2, 0}}};
  const auto all = hc::nearest_own_curves(lib, 1, "A", "A1", "A2", proj, own, 10);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_NEAR(all[0][0].y(), 0.1, 1e-12);  // A3 first
  EXPECT_NEAR(all[1][0].y(), 0.5, 1e-12);
  EXPECT_EQ(hc::nearest_own_curves(lib, 1, "A", "A1", "A2", proj, own, 1).size(), 1u);
  EXPECT_TRUE(hc::nearest_own_curves(lib, 1, "A", "A1", "A2", proj, own, 0).empty());
  EXPECT_TRUE(hc::nearest_own_curves(lib, 1, "C", "C1", "C2", proj, own, 5).empty());
}

TEST(Msrc12LibraryTest, EntriesAreTheAuthoredTriggerRepetitions) {
  // 30 Hz, x = t; APs at 1, 2, 3, 4 s; templates 2, fraction 0.5: repetitions 1 and 2 run from
  // 1.5 to 2.0 s and from 2.5 to 3.0 s (16 frames each), as evaluate_msrc12_pair authors them.
  hc::Msrc12Sequence s{"P_x", 4, "07", {}, {1.0, 2.0, 3.0, 4.0}};
  s.clip.rate_hz = 30.0;
  for (int i = 0; i <= 150; ++i) s.clip.frames.push_back({i / 30.0, xy(i / 30.0, 0.0)});
  hc::Msrc12Protocol p;
  p.templates = 2;
  p.template_fraction = 0.5;
  const auto lib = hc::build_msrc12_library({&s}, p);
  ASSERT_TRUE(lib) << lib.error().message;
  ASSERT_EQ(lib->entries.size(), 2u);
  for (std::size_t j = 0; j < 2; ++j) {
    const auto& e = lib->entries[j];
    EXPECT_EQ(e.person, "07");
    EXPECT_EQ(e.gesture, 4);
    ASSERT_EQ(e.frames.size(), 16u);
    EXPECT_NEAR(e.frames.front()(0), 1.5 + static_cast<double>(j), 1e-12);
    EXPECT_NEAR(e.frames.back()(0), 2.0 + static_cast<double>(j), 1e-12);
  }
}

TEST(Msrc12Test, UserTempoIsTheMeanOfTheLastPlausibleCycles) {
  // Acted APs 0, 2, 3, 7, 8.5: cycles 2, 1, 4, 1.5; authored cycle 2 (plausible: 1..4).
  const std::vector<double> aps{0.0, 2.0, 3.0, 7.0, 8.5};
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 0, 2.0, 1.0, 3), 1.0);        // no acted cycle yet
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 2, 2.0, 1.0, 1), 2.0);        // last cycle 1 s: twice as fast
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 2, 2.0, 1.0, 3), 2.0 / 1.5);  // mean of 2 and 1
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 4, 2.0, 1.0, 2), 2.0 / 2.75); // mean of 1.5 and 4
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 4, 2.0, 0.5, 1), std::sqrt(2.0 / 1.5));
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 4, 2.0, 0.0, 3), 1.0);        // weight 0: off
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo(aps, 3, 1.0, 1.0, 3), 1.0 / 1.5);  // authored 1: the 4 s cycle is skipped
  EXPECT_DOUBLE_EQ(hc::msrc12_user_tempo({0.0, 10.0}, 1, 2.0, 1.0, 3), 1.0); // only an implausible cycle
}

TEST(Msrc12SelfCalibrationTest, SelfScoreIsTheMedianHeldOutScoreAgainstTheOtherRepetitions) {
  // Three authored semicircles of radius 1, 1.2 and 1.5, 30 frames each, back to back (+10 still
  // frames). Held-out repetition k runs through a detector of the other two; the reference is the
  // brute-force subsequence DTW over the same frames (starts from a third of a repetition before
  // it), each template's distance divided by its eps = a x n x spread, lowest over the ends within
  // a fifth of a repetition (6 frames) of its end. The self score is the middle of the three.
  const double radius[] = {1.0, 1.2, 1.5};
  const int len = 30;
  const auto clip = clip_of(3 * len + 10, 1.0 / 30.0, [&](int i) {
    const int k = std::min(i / len, 2);
    const double u = std::min(1.0, static_cast<double>(i - k * len) / (len - 1));
    return xy(-radius[k] * std::cos(M_PI * u), radius[k] * std::sin(M_PI * u));
  });
  const std::vector<hc::Msrc12TemplateRange> ranges = {{0, 30, 1}, {30, 60, 2}, {60, 90, 3}};
  Eigen::Matrix<double, 9, Eigen::Dynamic> all(9, 90);
  for (int i = 0; i < 90; ++i) all.col(i) = clip.frames[static_cast<std::size_t>(i)].v;
  const auto fit = hc::pca_project(all);
  std::vector<std::vector<hc::Vec2>> curves;
  for (const auto& r : ranges) curves.emplace_back(fit.curve.begin() + static_cast<long>(r.begin), fit.curve.begin() + static_cast<long>(r.end));
  hc::TriggerConfig cfg;
  cfg.a = 1.0;
  cfg.confirm_s = 1.0;  // no firing (and re-arm) inside the scored stretch
  cfg.expect_max_score = 1.5;  // ignored: the calibration uses the plain rule
  std::vector<double> expected;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t from = ranges[k].begin - std::min<std::size_t>(ranges[k].begin, len / 3);
    const std::size_t to = std::min<std::size_t>(clip.size(), ranges[k].end + len / 5);
    std::vector<hc::Vec2> stream;
    for (std::size_t i = from; i < to; ++i) stream.push_back(fit.projection.project(clip.frames[i].v));
    double lo = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < 3; ++j) {
      if (j == k) continue;
      const auto d = hc::subsequence_dtw_bruteforce(stream, curves[j]);
      const double eps = hc::trigger_threshold(cfg, curves[j].size(), fit.projection.spread);
      for (std::size_t i = from; i < to; ++i)
        if (i + len / 5 + 1 >= ranges[k].end) lo = std::min(lo, d[i - from] / eps);
    }
    expected.push_back(lo);
  }
  EXPECT_GT(expected[0], 0.0);
  std::vector<double> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  const double s = hc::msrc12_self_score(clip, ranges, fit.projection, curves, cfg);
  EXPECT_NEAR(s, sorted[1], 1e-9) << expected[0] << " " << expected[1] << " " << expected[2];
  // One repetition gives nothing to compare with.
  EXPECT_TRUE(std::isnan(hc::msrc12_self_score(clip, {ranges[0]}, fit.projection, {curves[0]}, cfg)));
}

TEST(Msrc12SelfCalibrationTest, FactorIsTheSelfScoreOverTheTargetWithinTheCap) {
  const auto* seqs = msrc12_data();
  if (!seqs) GTEST_SKIP() << "no data at " << msrc12_dir();
  ASSERT_TRUE(*seqs);
  hc::Msrc12Protocol p;
  p.templates = 3;
  p.centre_tau_s = 3.0;
  auto off = hc::evaluate_msrc12_within((*seqs)->front(), p);
  ASSERT_TRUE(off) << off.error().message;
  EXPECT_TRUE(std::isnan(off->self_score));
  EXPECT_EQ(off->self_factor, 1.0);
  std::size_t capped = 0, free = 0;
  for (double target : {0.01, 0.3, 0.99}) {
    p.self_target = target;
    p.self_cap = 1.5;
    for (std::size_t i = 0; i < 20 && i < (*seqs)->size(); ++i) {
      auto r = hc::evaluate_msrc12_within((**seqs)[i], p);
      if (!r) continue;
      ASSERT_TRUE(std::isfinite(r->self_score));
      EXPECT_NEAR(r->self_factor, std::clamp(r->self_score / target, 1.0 / 1.5, 1.5), 1e-12);
      (std::abs(r->self_factor - 1.0) > 0.49 || std::abs(r->self_factor - 1.0 / 1.5) < 1e-12 ? capped : free) += 1;
    }
  }
  EXPECT_GT(capped, 0u);
  EXPECT_GT(free, 0u);
  // The factor multiplies a: at the cap it fires exactly as a 1.5x looser a without calibration.
  p.self_target = 0.01;
  auto cal = hc::evaluate_msrc12_within((*seqs)->front(), p);
  ASSERT_TRUE(cal);
  ASSERT_DOUBLE_EQ(cal->self_factor, 1.5);
  p.self_target = 0.0;
  p.trigger.a *= 1.5;
  auto loose = hc::evaluate_msrc12_within((*seqs)->front(), p);
  ASSERT_TRUE(loose);
  EXPECT_EQ(cal->detections, loose->detections);
  EXPECT_NE(cal->detections, off->detections);
}

namespace {
// A within sequence at 30 Hz: `upper` repetitions of the right hand's upper semicircle (radius
// 0.3 m, 45 frames, then 15 still), then `lower` repetitions of the lower one; an AP at the end of
// each semicircle.
// `upper` upper semicircles (radius 0.3 m), then `lower` arcs below the line, `lower_height` x 0.3 m
// deep, each ending in a pose held for 15 frames (its action point is where the pose is reached).
hc::Msrc12Sequence semicircle_sequence(int upper, int lower, double lower_height = 1.0) {
  hc::Msrc12Sequence s{"P0_synthetic", 1, "00", {}, {}};
  s.clip.rate_hz = 30.0;
  int k = 0;
  for (int rep = 0; rep < upper + lower; ++rep) {
    const double sign = rep < upper ? 1.0 : -lower_height;
    for (int i = 0; i < 60; ++i, ++k) {
      const double u = std::min(1.0, i / 44.0);
      hc::Vec9 v = hc::Vec9::Zero();
      v(6) = -0.3 * std::cos(M_PI * u);
      v(7) = sign * 0.3 * std::sin(M_PI * u);
      s.clip.frames.push_back({k / 30.0, v});
      if (i == 44) s.action_points.push_back(k / 30.0);
    }
  }
  return s;
}
}  // namespace

TEST(Msrc12Test, TeachingAMissLetsTheLaterRepetitionsOfTheNewWayFire) {
  // Authored: four upper semicircles (templates from APs 1..3). Acted: five flat arcs below the
  // line (0.09 m deep), which the upper templates never match. Taught at the first miss (1 s after
  // its AP), the flat arc becomes a repetition of the group: the first stays missed, the other four
  // fire. (With full lower semicircles, which are as far from the templates as the pose held after
  // them, the best match is that held pose and the jump to the next arc's start, not the arc.)
  const auto s = semicircle_sequence(4, 5, 0.3);
  hc::Msrc12Protocol p;
  p.templates = 3;
  auto plain = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->action_points, 5u);
  EXPECT_EQ(plain->matched, 0u);
  EXPECT_TRUE(plain->taught.empty());
  p.teach_misses = true;
  auto taught = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(taught) << taught.error().message;
  EXPECT_EQ(taught->matched, 4u);
  EXPECT_EQ(taught->false_detections, 0u);
  ASSERT_EQ(taught->taught.size(), 1u);
  EXPECT_NEAR(taught->taught[0], s.action_points[4] + p.window_s, 0.05);
  ASSERT_EQ(taught->taught_stored.size(), 1u);
  EXPECT_TRUE(taught->taught_stored[0]);
  EXPECT_GT(taught->taught_scores[0], 1.0);
  ASSERT_EQ(taught->missed_aps.size(), 1u);
  EXPECT_DOUBLE_EQ(taught->missed_aps[0], s.action_points[4]);
}

TEST(Msrc12Test, APlanePriorFromOtherPersonsTurnsTheGroupsPlane) {
  // Authored: upper semicircles of the right hand (coordinates 6, 7); acted: flat arcs below the
  // line, which the group's own plane (e6, e7) tells apart: nothing fires. Another person performed
  // gesture 1 in coordinates 6 and 8; with the prior alone (w = 1) the plane is (e6, e8), where an
  // arc above and one below the line are the same stroke along e6: every acted arc fires. The
  // author's own library entry (moving e7 and e8, which would keep e7 in the plane) is never used.
  const auto s = semicircle_sequence(4, 5, 0.3);
  hc::Msrc12Protocol p;
  p.templates = 3;
  const auto plain = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->matched, 0u);
  auto lib = std::make_shared<hc::Msrc12Library>();
  hc::Msrc12LibraryEntry other{"01", 1, {}, "P1_other"}, own{"00", 1, {}, "P0_other"};
  for (int i = 0; i < 45; ++i) {
    hc::Vec9 v = hc::Vec9::Zero(), w = hc::Vec9::Zero();
    v(6) = -0.3 * std::cos(M_PI * i / 44.0);
    v(8) = 0.3 * std::sin(M_PI * i / 44.0);
    w(7) = std::cos(M_PI * i / 44.0);
    w(8) = std::sin(M_PI * i / 44.0);
    other.frames.push_back(v);
    own.frames.push_back(w);
  }
  lib->entries = {other, own};
  p.library = lib;
  p.plane_prior_weight = 1.0;
  const auto turned = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(turned) << turned.error().message;
  EXPECT_EQ(turned->matched, turned->action_points);
  EXPECT_EQ(turned->action_points, 5u);
}

TEST(Msrc12Test, TheSpatialCheckVetoesAFiringWhoseMotionLeavesThePlane) {
  // Seven upper semicircles of the right hand (coordinates 6, 7; radii 0.30, 0.31, 0.29, 0.30,
  // then 0.30 three times), as semicircle_sequence draws them; the last two also swing the hand
  // 0.5 m forward (coordinate 8), which the group's plane (e6, e7) cannot see: all three acted
  // repetitions fire. In 9-D the two forward swings are far from every authored repetition
  // (further than 2 x the authored ones are from their nearest sibling), so the check keeps them
  // from becoming candidates: they never fire.
  hc::Msrc12Sequence s{"P0_synthetic", 1, "00", {}, {}};
  s.clip.rate_hz = 30.0;
  const double radius[] = {0.30, 0.31, 0.29, 0.30, 0.30, 0.30, 0.30};
  int k = 0;
  for (int rep = 0; rep < 7; ++rep)
    for (int i = 0; i < 60; ++i, ++k) {
      const double u = std::min(1.0, i / 44.0);
      hc::Vec9 v = hc::Vec9::Zero();
      v(6) = -radius[rep] * std::cos(M_PI * u);
      v(7) = radius[rep] * std::sin(M_PI * u);
      if (rep >= 5) v(8) = 0.5 * std::sin(M_PI * u);
      s.clip.frames.push_back({k / 30.0, v});
      if (i == 44) s.action_points.push_back(k / 30.0);
    }
  hc::Msrc12Protocol p;
  p.templates = 3;
  const auto plain = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->action_points, 3u);
  EXPECT_EQ(plain->matched, 3u);
  EXPECT_EQ(plain->spatial_vetoes, 0u);
  EXPECT_EQ(plain->spatial_reference, 0.0);  // off
  p.trigger.spatial_check = 2.0;
  const auto checked = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(checked) << checked.error().message;
  EXPECT_GT(checked->spatial_reference, 0.0);
  EXPECT_EQ(checked->matched, 1u);
  EXPECT_GE(checked->spatial_vetoes, 2u);  // candidate matches rejected: every frame of both swings' ends
  ASSERT_EQ(checked->missed_aps.size(), 2u);
  EXPECT_DOUBLE_EQ(checked->missed_aps[0], s.action_points[5]);
  EXPECT_EQ(checked->false_detections, 0u);
}

TEST(Msrc12Test, ACompetingGestureVetoesTheFiringsOnItsOwnPerformances) {
  // Authored: upper semicircles (gesture 1). Acted: one more upper one, then five flat arcs below
  // the line, which a loose a (3) lets gesture 1 fire on. The same person authored the flat arc as
  // gesture 2 in another sequence; run beside the group (rivals, ratio 1), it matches the flat
  // arcs better than gesture 1 does and vetoes those firings, and leaves the upper one alone.
  const auto s = semicircle_sequence(5, 5, 0.3);
  hc::Msrc12Protocol p;
  p.templates = 3;
  p.trigger.a = 3.0;
  const auto plain = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(plain) << plain.error().message;
  const std::size_t acted = plain->action_points;
  ASSERT_GE(acted, 6u);
  EXPECT_EQ(plain->matched, acted) << "gesture 1 fires on every acted arc, the flat ones too";
  auto lib = std::make_shared<hc::Msrc12Library>();
  hc::Msrc12LibraryEntry flat{"00", 2, {}, "P0_other"};
  for (int i = 0; i < 45; ++i) {  // one flat arc, as semicircle_sequence draws it
    hc::Vec9 v = hc::Vec9::Zero();
    v(6) = -0.3 * std::cos(M_PI * i / 44.0);
    v(7) = -0.3 * 0.3 * std::sin(M_PI * i / 44.0);
    flat.frames.push_back(v);
  }
  lib->entries.push_back(flat);
  lib->entries.push_back(hc::Msrc12LibraryEntry{"00", 2, flat.frames, s.id});  // the acted sequence's: never used
  lib->entries.push_back(hc::Msrc12LibraryEntry{"01", 3, flat.frames, "P1_other"});  // another person's: never used
  p.rivals = lib;
  p.rival_ratio = 1.0;
  const auto vetoed = hc::evaluate_msrc12_within(s, p);
  ASSERT_TRUE(vetoed) << vetoed.error().message;
  EXPECT_EQ(vetoed->rival_gestures, 1u);
  EXPECT_GE(vetoed->rival_vetoes, 5u) << "each flat arc's firing (a re-armed detector may fire again on its rest)";
  EXPECT_EQ(vetoed->matched, acted - 5) << "the upper semicircle still fires";
  EXPECT_EQ(vetoed->false_detections, 0u);
}
