#include <gtest/gtest.h>

#include <limits>

#include "core/replay.hpp"

namespace {

using hrc::collaboration::MotionClip;
using hrc::collaboration::Vec9;
using hrc::mocap::Replay;

MotionClip clip_of(int n, double dt, double t0 = 5.0) {
  MotionClip c;
  c.rate_hz = 1.0 / dt;
  for (int i = 0; i < n; ++i) c.frames.push_back({t0 + i * dt, Vec9::Constant(i)});
  return c;
}

TEST(MocapReplay, FramesAreDueAtTheirTimeFromTheFirstFrame) {
  Replay r(clip_of(4, 0.1), false);
  EXPECT_EQ(r.due(0.0).size(), 1u);  // frame 0 at t = 0 (the clip's own t0 is removed)
  EXPECT_TRUE(r.due(0.05).empty());
  auto d = r.due(0.2);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].seq, 1u);
  EXPECT_NEAR(d[1].replay_time_s, 0.2, 1e-12);
  EXPECT_EQ(d[1].pose[0], 2.0);
  EXPECT_EQ(r.due(10.0).size(), 1u);
  EXPECT_TRUE(r.finished());
  EXPECT_TRUE(r.due(20.0).empty());
}

TEST(MocapReplay, LoopsEvenlySpaced) {
  Replay r(clip_of(3, 0.1), true);
  EXPECT_NEAR(r.duration_s(), 0.3, 1e-12);
  auto d = r.due(0.65);  // passes 0 and 1 complete, pass 2 frame 0 at 0.6
  ASSERT_EQ(d.size(), 7u);
  EXPECT_NEAR(d[3].replay_time_s, 0.3, 1e-12);
  EXPECT_EQ(d[3].pose[0], 0.0);
  EXPECT_EQ(d[6].seq, 6u);
  EXPECT_FALSE(r.finished());
}

TEST(MocapReplay, AnUntrackedFrameOfTheTakeIsReplayedUntracked) {
  // A take row with nine empty cells is untracked (non-finite pose); the node sends it with
  // confidence 0 and position 0, so the collaboration service sees the tracker lose the user.
  auto c = clip_of(4, 0.1);
  c.frames[2].v.setConstant(std::numeric_limits<double>::quiet_NaN());
  Replay r(c, false);
  const auto d = r.due(1.0);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_TRUE(d[1].pose.allFinite());
  EXPECT_FALSE(d[2].pose.allFinite());
  EXPECT_TRUE(d[3].pose.allFinite());
}

TEST(MocapReplay, RejectsTooShortClip) {
  EXPECT_THROW(Replay(clip_of(1, 0.1), false), std::invalid_argument);
}

}  // namespace
