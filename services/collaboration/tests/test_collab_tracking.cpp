// Tracking loss (README "Beyond the paper" 17): gap bookkeeping, synthetic dropouts, and the model
// with untracked frames, against the model that passed them to DTW unchanged (GapPolicy::Raw).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/collaboration_model.hpp"
#include "core/eval_metrics.hpp"
#include "core/take_generator.hpp"
#include "core/take_io.hpp"
#include "core/tracking_dropouts.hpp"
#include "core/tracking_gap.hpp"
#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using hrc::collaboration::trigger_fixtures::semicircle_frames;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

hc::MotionFrame tracked(double t) { return {t, hc::Vec9::Constant(0.1)}; }
hc::MotionFrame untracked(double t) { return {t, hc::Vec9::Constant(kNaN)}; }

}  // namespace

TEST(TrackingGapTest, ClassifiesFramesByTheTimeSinceTheLastTrackedOne) {
  using S = hc::GapStep;
  hc::TrackingGap g(0.5);
  EXPECT_EQ(g.push(tracked(0.0)), S::Track);
  EXPECT_EQ(g.push(untracked(0.1)), S::Skip);
  EXPECT_EQ(g.push(untracked(0.5)), S::Skip);  // 0.5 s is not more than the limit
  EXPECT_EQ(g.push(untracked(0.6)), S::Lost);  // reported once ...
  EXPECT_TRUE(g.lost());
  EXPECT_EQ(g.push(untracked(0.7)), S::Skip);  // ... per gap
  EXPECT_DOUBLE_EQ(g.last_tracked(), 0.0);
  EXPECT_EQ(g.push(tracked(0.8)), S::Restored);
  EXPECT_DOUBLE_EQ(g.gap_s(), 0.8);
  EXPECT_FALSE(g.lost());
  EXPECT_EQ(g.push(tracked(0.9)), S::Track);
  EXPECT_EQ(g.push(untracked(1.0)), S::Skip);
  EXPECT_EQ(g.push(tracked(1.2)), S::Track);     // a short gap (0.3 s) is only bridged
  EXPECT_EQ(g.push(tracked(2.0)), S::Restored);  // a silence of the tracker is a gap too
  EXPECT_DOUBLE_EQ(g.gap_s(), 0.8);
  EXPECT_EQ(g.push(tracked(2.0)), S::Track);  // a duplicate: left to the resampler, which drops it
  EXPECT_EQ(g.push({kNaN, hc::Vec9::Zero()}), S::Skip);
  EXPECT_DOUBLE_EQ(g.last_tracked(), 2.0);

  // A stream that starts untracked (a Kinect before it finds the user) counts from its first frame.
  hc::TrackingGap s(0.5);
  EXPECT_EQ(s.push(untracked(5.0)), S::Skip);
  EXPECT_EQ(s.push(untracked(5.6)), S::Lost);
  EXPECT_EQ(s.push(tracked(5.7)), S::Restored);
  EXPECT_NEAR(s.gap_s(), 0.7, 1e-12);
  hc::TrackingGap q(0.5);
  EXPECT_EQ(q.push(untracked(5.0)), S::Skip);
  EXPECT_EQ(q.push(tracked(5.2)), S::Track);
}

TEST(DropoutTest, InjectsBurstsOfTheRequestedShareAndKeepsTheEnds) {
  hc::MotionClip clip;
  clip.rate_hz = 90.0;
  for (int i = 0; i < 90 * 600; ++i) clip.frames.push_back(tracked(i / 90.0));
  const hc::DropoutConfig cfg{0.2, 0.1, 1.0, 7};
  auto lost = hc::inject_dropouts(clip, cfg);
  ASSERT_TRUE(lost) << lost.error().message;
  EXPECT_NEAR(static_cast<double>(*lost) / static_cast<double>(clip.size()), 0.2, 0.03);
  EXPECT_TRUE(hc::is_tracked(clip.frames.front()));
  EXPECT_TRUE(hc::is_tracked(clip.frames.back()));
  std::size_t counted = 0, bursts = 0;
  for (std::size_t i = 0; i < clip.size();) {
    if (hc::is_tracked(clip.frames[i])) { ++i; continue; }
    std::size_t j = i;
    while (j < clip.size() && !hc::is_tracked(clip.frames[j])) ++j;
    const double len = static_cast<double>(j - i) / clip.rate_hz;  // frames [i, j) lost
    EXPECT_GE(len, 0.1 - 1e-9);
    EXPECT_LE(len, 1.0 + 1.0 / clip.rate_hz);
    counted += j - i;
    ++bursts;
    i = j;
  }
  EXPECT_EQ(counted, *lost);
  EXPECT_GT(bursts, 100u);  // 600 s at 20 % in bursts of 0.55 s on average: about 220

  hc::MotionClip same = clip;
  EXPECT_EQ(hc::inject_dropouts(same, {0.0, 0.1, 1.0, 7}).value(), 0u);
  EXPECT_EQ(hc::inject_dropouts(clip, {0.6, 0.1, 1.0, 7}).error().message, "dropout fraction must be in [0, 0.5], got 0.600000");
  EXPECT_EQ(hc::inject_dropouts(clip, {0.1, 0.5, 0.2, 7}).error().message, "dropout lengths need 0 < min_s <= max_s <= 10 s");
}

namespace {

// A trigger group: the upper semicircle of the right hand (frames 20..79 of the clip).
hc::AuthoredTask semicircle_task() { return hrc::collaboration::trigger_fixtures::semicircle_arc_task("tracking"); }

std::vector<hc::Event> act(const std::vector<hc::Vec9>& frames, hc::GapPolicy policy) {
  hc::ModelConfig cfg;
  cfg.gap_policy = policy;
  auto model = hc::CollaborationModel::create(semicircle_task(), cfg);
  EXPECT_TRUE(model) << model.error().message;
  std::vector<hc::Event> ev;
  for (std::size_t i = 0; model && i < frames.size(); ++i) model->push({static_cast<double>(i) / 90.0, frames[i]}, ev);
  return ev;
}

std::vector<double> fired(const std::vector<hc::Event>& ev) {
  std::vector<double> t;
  for (const auto& e : ev)
    if (const auto* f = std::get_if<hc::TriggerFired>(&e)) t.push_back(f->time);
  return t;
}

}  // namespace

TEST(TrackingLossTest, AGestureWithAnUntrackedStretchStillFires) {
  // The semicircle is performed from frame 40 to 99; frames 50..64 (0.17 s) are untracked.
  auto frames = semicircle_frames(1.0, 40);
  for (std::size_t i = 50; i < 65; ++i) frames[i].setConstant(kNaN);
  const auto bridged = fired(act(frames, hc::GapPolicy::Bridge));
  ASSERT_EQ(bridged.size(), 1u);
  EXPECT_NEAR(bridged[0], 99.0 / 90.0, 0.2);
  EXPECT_EQ(fired(act(frames, hc::GapPolicy::Hold)).size(), 1u);
  // Passed to DTW unchanged, the NaN frames make every alignment through them NaN: no firing.
  EXPECT_TRUE(fired(act(frames, hc::GapPolicy::Raw)).empty());
}

TEST(TrackingLossTest, ALongGapIsReportedOnceAndAgainWhenTrackingReturns) {
  // 40 still frames, 1 s untracked (frames 40..129), then the gesture (130..189) and 40 still.
  std::vector<hc::Vec9> frames(40, semicircle_frames(1.0, 0).front());
  frames.insert(frames.end(), 90, hc::Vec9::Constant(kNaN));
  const auto gesture = semicircle_frames(1.0, 40);
  frames.insert(frames.end(), gesture.begin() + 40, gesture.end());
  auto model = hc::CollaborationModel::create(semicircle_task(), {});
  ASSERT_TRUE(model) << model.error().message;
  std::vector<hc::Event> ev;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::size_t before = ev.size();
    model->push({static_cast<double>(i) / 90.0, frames[i]}, ev);
    // While the user is not seen, nothing is stepped: no progress, no firing, only the report.
    if (i >= 40 && i < 130) {
      for (std::size_t k = before; k < ev.size(); ++k) EXPECT_TRUE(std::holds_alternative<hc::TrackingLost>(ev[k])) << i;
    }
  }
  std::vector<hc::TrackingLost> lost;
  std::vector<hc::TrackingRestored> restored;
  for (const auto& e : ev) {
    if (const auto* l = std::get_if<hc::TrackingLost>(&e)) lost.push_back(*l);
    if (const auto* r = std::get_if<hc::TrackingRestored>(&e)) restored.push_back(*r);
  }
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_DOUBLE_EQ(lost[0].last_tracked, 39.0 / 90.0);
  EXPECT_GT(lost[0].time, 39.0 / 90.0 + 0.5);  // the first untracked frame past the limit
  EXPECT_LE(lost[0].time, 39.0 / 90.0 + 0.5 + 1.0 / 90.0 + 1e-9);
  ASSERT_EQ(restored.size(), 1u);
  EXPECT_DOUBLE_EQ(restored[0].time, 130.0 / 90.0);
  EXPECT_NEAR(restored[0].gap_s, 91.0 / 90.0, 1e-9);
  // When tracking returns, the gap is bridged and the gesture after it fires.
  const auto f = fired(ev);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0], 189.0 / 90.0, 0.2);
}

namespace {

struct Outcome {
  double detected_pct, progress_pct;
};

// Generated takes, every ordered pair of 2 users, the acted take with 20 % of its frames lost in
// 0.1-1 s bursts.
Outcome act_generated(hc::GapPolicy policy) {
  hc::GeneratorConfig g;
  g.users = 2;
  g.seed = 3;
  const auto users = hc::generate_takes(g).value();
  hc::ModelConfig cfg;
  cfg.trigger.a = 0.8;
  cfg.trigger.confirm_s = 0.05;
  cfg.gap_policy = policy;
  std::vector<hc::PairEval> pairs;
  for (std::size_t u = 0; u < users.size(); ++u)
    for (std::size_t i = 0; i < users[u].size(); ++i)
      for (std::size_t j = 0; j < users[u].size(); ++j) {
        if (i == j) continue;
        hc::Take lossy = users[u][j];
        EXPECT_TRUE(hc::inject_dropouts(lossy.clip, {0.2, 0.1, 1.0, 11 * u + j}));
        pairs.push_back(hc::evaluate_pair(users[u][i], lossy, cfg).value());
      }
  const auto s = hc::summarize(pairs);
  return {s["triggers"]["detected_pct"].get<double>(), s["progress"]["error_pct"]["mean"].get<double>()};
}

}  // namespace

TEST(TrackingLossTest, BridgingKeepsDetectionAndProgressWhereRawFramesBreakThem) {
  const Outcome bridge = act_generated(hc::GapPolicy::Bridge);
  const Outcome hold = act_generated(hc::GapPolicy::Hold);
  const Outcome raw = act_generated(hc::GapPolicy::Raw);
  EXPECT_GE(bridge.detected_pct, 98.0);
  EXPECT_LT(bridge.progress_pct, 5.0);
  EXPECT_GE(bridge.detected_pct, hold.detected_pct);
  EXPECT_LT(bridge.progress_pct, hold.progress_pct);
  EXPECT_LT(raw.detected_pct, 60.0);
  EXPECT_GT(raw.progress_pct, 20.0);
}

TEST(TrackingLossTest, AGapLongerThanTheBridgeLimitIsNotMadeUp) {
  // The user is lost in an Empty group for 1 s, then for 20 s. The 1 s gap is interpolated when
  // tracking returns (about 90 frames stepped at once: as many progress events); the 20 s one is
  // not (1800 made-up frames otherwise): the stream continues at the frame after it.
  auto model = hc::CollaborationModel::create(semicircle_task(), {});
  ASSERT_TRUE(model) << model.error().message;
  const hc::Vec9 still = semicircle_frames(1.0, 0).front();
  std::vector<hc::Event> ev;
  const auto progress_events = [&] {
    return std::count_if(ev.begin(), ev.end(), [](const hc::Event& e) { return std::holds_alternative<hc::SyncProgress>(e); });
  };
  model->push({0.0, still}, ev);
  model->push({0.1, hc::Vec9::Constant(kNaN)}, ev);
  ev.clear();
  model->push({1.1, still}, ev);  // 1.1 s after the last tracked frame
  EXPECT_GE(progress_events(), 95);
  model->push({1.2, hc::Vec9::Constant(kNaN)}, ev);
  ev.clear();
  model->push({21.2, still}, ev);  // 20.1 s
  ASSERT_FALSE(ev.empty());
  EXPECT_TRUE(std::holds_alternative<hc::TrackingRestored>(ev.front()));
  EXPECT_LE(progress_events(), 1);
  hc::ModelConfig cfg;
  cfg.max_bridge_s = 0.2;  // below max_gap_s
  EXPECT_EQ(hc::validate(cfg).error().message, "max_bridge_s must be in [max_gap_s, 60]");
}

TEST(TrackingLossTest, OfABatchOnlyTheLatestProgressAndSetpointOfEachGroupArePublished) {
  using K = hc::RobotCommand::Kind;
  const std::vector<hc::Event> ev{
      hc::SyncProgress{"arm", 0, "S1", hc::GroupType::Synchronize, 0.1, 1.0},
      hc::RobotCommand{"arm", 0, K::Setpoint, "carry", {}, 1.0},
      hc::SyncProgress{"cam", 0, "S1", hc::GroupType::Synchronize, 0.2, 1.0},
      hc::SyncProgress{"arm", 0, "S1", hc::GroupType::Synchronize, 0.3, 1.1},
      hc::RobotCommand{"arm", 0, K::Setpoint, "carry", {}, 1.1},
      hc::TriggerFired{"arm", 1, "G1", 1.1, 0.5},
      hc::RobotCommand{"arm", 1, K::StartAction, "hand_over", {}, 1.1},
      hc::SyncProgress{"arm", 2, "S2", hc::GroupType::Synchronize, 0.0, 1.1},
  };
  EXPECT_EQ(hc::superseded_reports(ev), (std::vector<bool>{true, true, false, false, false, false, false, false}));
}

TEST(TrackingLossTest, MaxGapOutsideItsRangeIsRefused) {
  hc::ModelConfig cfg;
  for (double bad : {0.0, -1.0, 10.5, kNaN}) {
    cfg.max_gap_s = bad;
    const auto st = hc::validate(cfg);
    ASSERT_FALSE(st) << bad;
    EXPECT_EQ(st.error().message, "max_gap_s must be in (0, 10]");
  }
}

TEST(DropoutTest, FillingUntrackedFramesInterpolatesOrHoldsAsTheLiveModel) {
  // Scalar x in coordinate 0 (the others 0): t = 0..6 s, frames 0, 2, 3 and 6 untracked.
  const auto clip_with = [](std::initializer_list<double> xs) {
    hc::MotionClip c;
    c.rate_hz = 1.0;
    double t = 0.0;
    for (double x : xs) {
      hc::MotionFrame f{t, hc::Vec9::Zero()};
      if (std::isnan(x)) f.v.setConstant(kNaN);
      else f.v(0) = x;
      c.frames.push_back(f);
      t += 1.0;
    }
    return c;
  };
  const auto xs = [](const hc::MotionClip& c) {
    std::vector<double> out;
    for (const auto& f : c.frames) out.push_back(f.v(0));
    return out;
  };
  auto bridged = clip_with({kNaN, 1.0, kNaN, kNaN, 4.0, 10.0, kNaN});
  EXPECT_EQ(hc::fill_untracked(bridged, hc::GapPolicy::Bridge), 4u);
  // Between 1 (t = 1) and 4 (t = 4): 2 and 3; before the first tracked frame, and after the last: the nearest.
  EXPECT_EQ(xs(bridged), (std::vector<double>{1.0, 1.0, 2.0, 3.0, 4.0, 10.0, 10.0}));
  for (const auto& f : bridged.frames) EXPECT_TRUE(hc::is_tracked(f));
  auto held = clip_with({kNaN, 1.0, kNaN, kNaN, 4.0, 10.0, kNaN});
  EXPECT_EQ(hc::fill_untracked(held, hc::GapPolicy::Hold), 4u);
  EXPECT_EQ(xs(held), (std::vector<double>{1.0, 1.0, 1.0, 1.0, 4.0, 10.0, 10.0}));
  auto raw = clip_with({kNaN, 1.0});
  EXPECT_EQ(hc::fill_untracked(raw, hc::GapPolicy::Raw), 0u);
  EXPECT_FALSE(hc::is_tracked(raw.frames[0]));
  auto none = clip_with({kNaN, kNaN});
  EXPECT_EQ(hc::fill_untracked(none, hc::GapPolicy::Bridge), 0u);
}

TEST(TrackingLossTest, ATrackerWhoseClockStartsAgainIsANewStream) {
  // Half a gesture on the old clock (t = 100 s ...), then the tracker restarts at t = 0 and the user
  // performs the whole gesture. Before, every frame older than the last one was dropped, for good.
  auto model = hc::CollaborationModel::create(semicircle_task(), {});
  ASSERT_TRUE(model) << model.error().message;
  const auto gesture = semicircle_frames(1.0, 40);
  std::vector<hc::Event> ev;
  for (std::size_t i = 0; i < 70; ++i) model->push({100.0 + static_cast<double>(i) / 90.0, gesture[i]}, ev);
  EXPECT_TRUE(fired(ev).empty());
  // Frames of another clock interleaved with this one are dropped: no restart.
  for (int k = 0; k < 5; ++k) {
    ev.clear();
    model->push({0.1 + 0.01 * k, gesture[69]}, ev);
    EXPECT_TRUE(ev.empty()) << k;
    model->push({100.0 + (70.0 + k) / 90.0, gesture[69]}, ev);
    EXPECT_TRUE(fired(ev).empty());
  }
  ev.clear();
  // Three frames in a row on the new clock: a restart (the third starts the new stream).
  model->push({0.1, gesture[69]}, ev);
  model->push({0.2, gesture[69]}, ev);
  EXPECT_TRUE(ev.empty());
  model->push({0.3, gesture[69]}, ev);
  ASSERT_FALSE(ev.empty());
  const auto* r = std::get_if<hc::StreamRestarted>(&ev.front());
  ASSERT_NE(r, nullptr);
  EXPECT_DOUBLE_EQ(r->time, 0.3);
  EXPECT_DOUBLE_EQ(r->previous, 100.0 + 74.0 / 90.0);
  ev.clear();
  for (std::size_t i = 0; i < gesture.size(); ++i) model->push({1.0 + static_cast<double>(i) / 90.0, gesture[i]}, ev);
  const auto f = fired(ev);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0], 1.0 + 99.0 / 90.0, 0.2);
  for (const auto& e : ev) EXPECT_FALSE(std::holds_alternative<hc::StreamRestarted>(e));  // once
  // A small step back (out-of-order delivery) is dropped, not a restart.
  ev.clear();
  model->push({1.0 + 139.0 / 90.0 - 0.2, gesture[0]}, ev);
  EXPECT_TRUE(ev.empty());
}

TEST(TakeFormatTest, AnUntrackedFrameIsItsTimeAndNineEmptyCellsAndSurvivesResampling) {
  const std::string csv = std::string(hc::kTakeCsvHeader) + "\n"
                          "0.0,1,1,1,2,2,2,3,3,3\n"
                          "0.1,,,,,,,,,\n"
                          "0.2, , , , , , , , , \n"
                          "0.3,1,1,1,2,2,2,3,3,3\n"
                          "0.4,1,1,1,2,2,2,3,3,3\n";
  auto clip = hc::parse_take_csv(csv, "lost.csv");
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->size(), 5u);
  EXPECT_TRUE(hc::is_tracked(clip->frames[0]));
  EXPECT_FALSE(hc::is_tracked(clip->frames[1]));
  EXPECT_FALSE(hc::is_tracked(clip->frames[2]));
  EXPECT_DOUBLE_EQ(clip->frames[2].t, 0.2);
  // Written back the same way, and read again to the same frames.
  const std::string out = hc::format_take_csv(*clip);
  EXPECT_NE(out.find("\n0.10000,,,,,,,,,\n"), std::string::npos) << out;
  auto again = hc::parse_take_csv(out, "again.csv");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_FALSE(hc::is_tracked(again->frames[1]));
  EXPECT_TRUE(hc::is_tracked(again->frames[3]));
  // Resampled (the mocap replay does this), frames next to a lost one are lost, the others kept.
  auto r = hc::resample(*clip, 20.0);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->size(), 9u);
  EXPECT_TRUE(hc::is_tracked(r->frames[0]));
  EXPECT_FALSE(hc::is_tracked(r->frames[3]));
  EXPECT_TRUE(hc::is_tracked(r->frames[7]));
  // Some cells empty but not all: an error naming the line and the field.
  const auto bad = hc::parse_take_csv(std::string(hc::kTakeCsvHeader) + "\n0.0,1,1,1,2,2,2,3,3,3\n0.1,1,,1,2,2,2,3,3,3\n", "bad.csv");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.csv:3"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("head_y"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("all nine coordinates empty"), std::string::npos) << bad.error().message;
}
