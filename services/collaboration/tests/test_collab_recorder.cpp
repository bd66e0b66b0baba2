// TakeRecorder (hrc collab record's core) and frame_from_points (the service's tracking rule): a
// recorded stream reads back as the take it was, untracked frames stay untracked, and frames
// out of order or numbered past a gap are counted, not written.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "core/take_io.hpp"
#include "core/take_recorder.hpp"
#include "core/tracked_frame.hpp"

namespace hc = hrc::collaboration;

namespace {

hc::Vec9 pose(double k) {
  hc::Vec9 v;
  for (int i = 0; i < 9; ++i) v(i) = 0.1 * i + 0.01 * k;
  return v;
}

}  // namespace

TEST(TrackedFrameTest, APointBelowTheConfidenceAllZeroOrNotFiniteMakesTheFrameUntracked) {
  const std::array<hc::TrackedPosition, 3> ok{{{0.1, 1.6, 2.0, 1.0}, {-0.3, 1.0, 1.9, 0.9}, {0.3, 1.0, 1.9, 0.6}}};
  const hc::Vec9 v = hc::frame_from_points(ok, 0.5);
  ASSERT_TRUE(v.allFinite());
  EXPECT_DOUBLE_EQ(v(0), 0.1);
  EXPECT_DOUBLE_EQ(v(4), 1.0);
  EXPECT_DOUBLE_EQ(v(8), 1.9);
  EXPECT_FALSE(hc::frame_from_points(ok, 0.7).allFinite()) << "the right hand's 0.6 is below 0.7";
  auto zero = ok;
  zero[1] = {0.0, 0.0, 0.0, 1.0};  // Kinect's "not tracked"
  EXPECT_FALSE(hc::frame_from_points(zero, 0.0).allFinite());
  auto one_zero = ok;
  one_zero[1].x = 0.0;  // a coordinate may be 0
  EXPECT_TRUE(hc::frame_from_points(one_zero, 0.0).allFinite());
  auto nan = ok;
  nan[2].z = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(hc::frame_from_points(nan, 0.0).allFinite());
}

TEST(TakeRecorderTest, ARecordedStreamReadsBackAsTheTakeFromItsFirstFrame) {
  std::ostringstream out;
  hc::TakeRecorder rec(out);
  const double t0 = 1'700'000'000.25;  // a wall-clock stamp: the take starts at 0
  const hc::Vec9 lost = hc::Vec9::Constant(std::numeric_limits<double>::quiet_NaN());
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(rec.add(t0 + k / 90.0, k == 4 ? lost : pose(k), 100 + k));
  EXPECT_EQ(rec.counts().frames, 10u);
  EXPECT_EQ(rec.counts().untracked, 1u);
  EXPECT_NEAR(rec.counts().duration_s, 9 / 90.0, 1e-6);  // a double holds a wall-clock stamp to 0.24 us

  const auto clip = hc::parse_take_csv(out.str(), "recorded.csv");
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->size(), 10u);
  for (int k = 0; k < 10; ++k) {
    const auto& f = clip->frames[static_cast<std::size_t>(k)];
    EXPECT_NEAR(f.t, k / 90.0, 1e-5) << k;
    if (k == 4) {
      EXPECT_FALSE(f.v.allFinite()) << "an untracked frame reads back untracked";
      continue;
    }
    EXPECT_LT((f.v - pose(k)).cwiseAbs().maxCoeff(), 1e-5) << k;
  }
  EXPECT_NEAR(clip->rate_hz, 90.0, 0.5);
}

TEST(TakeRecorderTest, FramesOutOfOrderAreDroppedAndGapsInTheirNumbersAreCountedAsLost) {
  std::ostringstream out;
  hc::TakeRecorder rec(out);
  EXPECT_TRUE(rec.add(10.0, pose(0), 1));
  EXPECT_TRUE(rec.add(10.1, pose(1), 2));
  EXPECT_FALSE(rec.add(10.1, pose(2), 3)) << "not later than the last row";
  EXPECT_FALSE(rec.add(10.05, pose(3), 4));
  EXPECT_FALSE(rec.add(std::numeric_limits<double>::quiet_NaN(), pose(3), 5));
  EXPECT_TRUE(rec.add(10.5, pose(4), 9));  // 6, 7, 8 never came (3-5 came, out of order)
  EXPECT_EQ(rec.counts().frames, 3u);
  EXPECT_EQ(rec.counts().out_of_order, 3u);
  EXPECT_EQ(rec.counts().lost, 6u) << "3, 4, 5 were dropped, 6, 7, 8 never came: the seq of written rows jumps 2 -> 9";
  EXPECT_TRUE(rec.add(10.6, pose(5), 2)) << "a tracker that restarts its numbering is no loss";
  EXPECT_EQ(rec.counts().lost, 6u);
  const auto clip = hc::parse_take_csv(out.str(), "recorded.csv");
  ASSERT_TRUE(clip) << clip.error().message;
  ASSERT_EQ(clip->size(), 4u);
  EXPECT_NEAR(clip->frames[2].t, 0.5, 1e-9);
}

TEST(TakeRecorderTest, NothingIsWrittenAfterTheStreamFailed) {
  std::ostringstream out;
  hc::TakeRecorder rec(out);
  EXPECT_TRUE(rec.add(0.0, pose(0), 0));
  out.setstate(std::ios::badbit);  // as a full disk does
  EXPECT_FALSE(rec.good());
  EXPECT_FALSE(rec.add(0.1, pose(1), 1));
  EXPECT_EQ(rec.counts().frames, 1u);
}
