#include <gtest/gtest.h>

#include <cmath>

#include "hoi/grasp_dataset.hpp"
#include "hoi/hand_preprocess.hpp"

namespace hv = hrc::vision;

namespace {
const std::string kDir = HRC_SHARED_DATA_DIR "/grasping-patterns";
}

// The 7 raw sessions shipped with the data must reproduce the upstream preprocessed files.
class HoiPreprocessUpstreamTest : public testing::TestWithParam<std::string> {};

TEST_P(HoiPreprocessUpstreamTest, ReproducesPreprocessedFile) {
  const std::string name = GetParam() + "_pedro_1.json";
  const auto raw = hv::load_raw_session(kDir + "/raw/" + name);
  const auto ours = hv::preprocess_session(raw);
  const auto ref = hv::load_preprocessed(kDir + "/" + name);
  ASSERT_EQ(ours.size(), ref.size());
  double worst = 0;
  for (std::size_t f = 0; f < ref.size(); ++f) {
    for (std::size_t p = 0; p < 21; ++p) {
      for (std::size_t c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(ours[f][p][c] - ref[f][p][c])));
    }
  }
  EXPECT_LT(worst, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Objects, HoiPreprocessUpstreamTest,
                         testing::Values("ball", "bottle", "cube", "phone", "plier", "screwdriver", "woodblock"));

TEST(HoiPreprocessTest, NormaliseHandCentresAndScales) {
  hv::HandLandmarks h{};
  for (std::size_t i = 0; i < 21; ++i) h[i] = {static_cast<float>(i), 2.0f * static_cast<float>(i), 1.0f};
  const auto n = hv::normalise_hand(h);
  // centroid x = 10, y = 20; max |coord| = 20 (y of point 0 and 20): y maps to 0 and 1.
  EXPECT_FLOAT_EQ(n[0][1], 0.0f);
  EXPECT_FLOAT_EQ(n[20][1], 1.0f);
  EXPECT_FLOAT_EQ(n[10][0], 0.5f);
  EXPECT_FLOAT_EQ(n[0][0], 0.25f);  // (-10/20 + 1) / 2
  EXPECT_FLOAT_EQ(n[5][2], 0.5f);
}

TEST(HoiPreprocessTest, PicksHandNearRightWrist) {
  hv::RawFrame f;
  hv::PoseLandmarks pose{};
  for (int i : {15, 17, 19, 21}) pose[static_cast<std::size_t>(i)] = {0.2f, 0.5f, 0.f};  // left hand at x=0.2
  for (int i : {16, 18, 20, 22}) pose[static_cast<std::size_t>(i)] = {0.8f, 0.5f, 0.f};  // right hand at x=0.8
  f.pose = pose;
  hv::RawHand left, right;
  for (auto& p : left.image) p = {0.25f, 0.5f, 0.f};
  for (auto& p : right.image) p = {0.7f, 0.5f, 0.f};
  f.hands = {left};
  EXPECT_FALSE(hv::select_right_hand(f));  // only the left hand: frame dropped
  f.hands = {left, right};
  EXPECT_EQ(hv::select_right_hand(f), 1u);
  f.pose.reset();
  EXPECT_FALSE(hv::select_right_hand(f));
}

TEST(HoiDatasetTest, LoadsBySessionAndClass) {
  const auto s = hv::load_grasp_dir(kDir, {"bottle", "cube"}, {"ball"}, {3});
  std::size_t negatives = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    negatives += s.label[i] == -1;
    EXPECT_EQ(s.group[i].back(), '3');
  }
  EXPECT_GT(negatives, 0u);
  EXPECT_GT(s.x.size(), negatives);
  EXPECT_THROW((void)hv::load_grasp_dir("/nonexistent", {"a"}, {}, {}), std::runtime_error);
}
