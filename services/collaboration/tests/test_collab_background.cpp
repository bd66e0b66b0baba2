// evaluate_background (hrc collab eval-background): each Trigger group awaited over a whole stream
// fires at each performance of its gesture, re-armed after each firing, and never at other motion;
// bad streams and tasks are errors that name what is wrong.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/background_eval.hpp"
#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using namespace hrc::collaboration::trigger_fixtures;

namespace {

/// The frames in order at 90 Hz from t = 0.
hc::MotionClip stream_of(const std::vector<std::vector<hc::Vec9>>& parts) {
  hc::MotionClip c;
  c.rate_hz = 90.0;
  for (const auto& p : parts)
    for (const auto& v : p) c.frames.push_back({static_cast<double>(c.frames.size()) / 90.0, v});
  return c;
}

/// The arc while the left hand sweeps 1.5 m sideways (its shadow on the arc's plane is the arc),
/// then the plain arc.
hc::MotionClip swept_then_plain_arc() {
  auto sweep = semicircle_frames(1.0, 40);
  for (std::size_t i = 0; i < sweep.size(); ++i)
    sweep[i](3) = 1.5 * std::clamp((static_cast<double>(i) - 40.0) / 59.0, 0.0, 1.0);
  return stream_of({sweep, semicircle_frames(1.0, 40)});
}

/// On swept_then_plain_arc: both arcs fire with the default model, only the plain one with `cfg`.
void expect_only_the_plain_arc_fires_with(const hc::AuthoredTask& task, const hc::ModelConfig& cfg) {
  const auto stream = swept_then_plain_arc();
  const auto off = hc::evaluate_background(task, "arm", stream, {});
  ASSERT_TRUE(off) << off.error().message;
  ASSERT_EQ(off->groups[0].firings.size(), 2u);
  const auto on = hc::evaluate_background(task, "arm", stream, cfg);
  ASSERT_TRUE(on) << on.error().message;
  ASSERT_EQ(on->groups[0].firings.size(), 1u) << "only the plain arc";
  EXPECT_NEAR(on->groups[0].firings[0], (140.0 + 99.0) / 90.0, 0.2);
}

}  // namespace

TEST(BackgroundEvalTest, TheGroupFiresAtEachPerformanceOfItsGestureAndNowhereElse) {
  // The arc task's trigger is the upper semicircle. The stream: a lower semicircle, three upper
  // ones, a lower one (each 60 moving frames between 40 still ones, 140 frames). The upper arcs'
  // moving frames end at frames 140 + 99, 280 + 99, 420 + 99: one firing near each, none on the
  // lower arcs, which never come below the threshold (TeachMissedTest).
  const auto task = semicircle_arc_task("background");
  const auto up = semicircle_frames(1.0, 40), down = semicircle_frames(-1.0, 40);
  const auto stream = stream_of({down, up, up, up, down});
  const auto r = hc::evaluate_background(task, "arm", stream, {});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->robot, "arm");
  EXPECT_EQ(r->frames, 700u);
  EXPECT_EQ(r->untracked, 0u);
  EXPECT_NEAR(r->minutes, 699.0 / 90.0 / 60.0, 1e-9);
  ASSERT_EQ(r->groups.size(), 1u);
  const auto& g = r->groups[0];
  EXPECT_EQ(g.name, "arc");
  EXPECT_EQ(g.group, 1u) << "full sequence: Empty, arc, Empty";
  ASSERT_EQ(g.firings.size(), 3u);
  ASSERT_EQ(g.firing_scores.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.firings[static_cast<std::size_t>(k)], (140.0 * (k + 1) + 99.0) / 90.0, 0.2) << k;
    EXPECT_LT(g.firing_scores[static_cast<std::size_t>(k)], 1.0) << k;
  }
  EXPECT_EQ(r->firings(), 3u);
  EXPECT_NEAR(g.per_minute(r->minutes), 3.0 / r->minutes, 1e-9);
  EXPECT_LT(g.lowest_score, 1.0);
  EXPECT_GT(g.lowest_at, 140.0 / 90.0);

  // Without the upper arcs nothing fires; the lowest score says how near the motion came.
  const auto none = hc::evaluate_background(task, "arm", stream_of({down, down, down}), {});
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_TRUE(none->groups[0].firings.empty());
  EXPECT_EQ(none->firings(), 0u);
  EXPECT_GE(none->groups[0].lowest_score, 1.0);
}

TEST(BackgroundEvalTest, AnUntrackedStretchIsCountedAndFiresNothing) {
  const auto task = semicircle_arc_task("background");
  auto stream = stream_of({semicircle_frames(1.0, 40), semicircle_frames(1.0, 40)});
  for (std::size_t i = 150; i < 280; ++i)  // the second arc (moving frames 180..239) is not tracked
    stream.frames[i].v.setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto r = hc::evaluate_background(task, "arm", stream, {});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->untracked, 130u);
  EXPECT_EQ(r->groups[0].firings.size(), 1u);
}

TEST(BackgroundEvalTest, ErrorsNameTheRobotTheFrameOrTheMissingTrigger) {
  const auto task = semicircle_arc_task("background");
  const auto stream = stream_of({semicircle_frames(1.0, 40)});
  auto r = hc::evaluate_background(task, "crane", stream, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no robot named 'crane'"), std::string::npos) << r.error().message;
  r = hc::evaluate_background(task, "arm", stream_of({{hc::Vec9::Zero()}}), {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("fewer than 2 frames"), std::string::npos) << r.error().message;
  auto back = stream;
  back.frames[7].t = back.frames[6].t;
  r = hc::evaluate_background(task, "arm", back, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("does not increase at frame 7"), std::string::npos) << r.error().message;
  auto sync = task;
  sync.robots[0] = hc::TaskSequence("arm");
  ASSERT_TRUE(sync.robots[0].add_group({"carry", hc::GroupType::Synchronize, 20, 80}, sync.clip.size()));
  r = hc::evaluate_background(sync, "arm", stream, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("robot 'arm' of task 'background' has no Trigger group"), std::string::npos)
      << r.error().message;
}

TEST(BackgroundEvalTest, WithAnExampleTheSpatialCheckKeepsTheShadowOfTheGestureFromFiring) {
  // The stream of the out-of-plane test below: the arc while the left hand sweeps 1.5 m, then the
  // plain arc. The group has one example, the arc 5 % larger: the performances lie about 0.01 m
  // apart (length-normalised 9-D DTW), the swept arc far more than 3 x that from both, the plain
  // arc at 0 from the group's own. With trigger.spatial_check 3 only the plain arc fires.
  auto task = semicircle_arc_task("spatial");
  auto example = semicircle_frames(1.0, 0);
  for (auto& v : example) v *= 1.05;
  ASSERT_TRUE(task.robots[0].add_example(0, example, task.clip.rate_hz));
  hc::ModelConfig checked;
  checked.trigger.spatial_check = 3.0;
  expect_only_the_plain_arc_fires_with(task, checked);
}

TEST(BackgroundEvalTest, AMotionWhoseShadowOnThePlaneIsTheGestureFiresOnlyWithoutTheOutOfPlaneGate) {
  // The arc's plane is the right hand's x-y (its authored performance lies in it: reference 0).
  // The stream performs the arc while the left hand sweeps 1.5 m sideways: about 0.7 of its motion
  // lies across the plane. The paper's detector sees only the plane's shadow and fires; with the
  // gate at 0.3 (ModelConfig trigger.plane_max_out) the model does not, and the plain arc still fires.
  hc::ModelConfig gated;
  gated.trigger.plane_max_out = 0.3;
  expect_only_the_plain_arc_fires_with(semicircle_arc_task("background"), gated);
}
