#include <gtest/gtest.h>

#include "hrc/ml/thresholds.hpp"

using hrc::ml::apply_thresholds;
using hrc::ml::select_threshold;

TEST(ApplyThresholdsTest, RejectsBelowClassThreshold) {
  const std::vector<float> thr{2.0f, 5.0f};
  EXPECT_EQ(apply_thresholds({3.0f, 1.0f}, thr), 0u);
  EXPECT_EQ(apply_thresholds({1.0f, 4.0f}, thr), std::nullopt);  // arg-max 1 but 4 < 5
  EXPECT_EQ(apply_thresholds({1.0f, 6.0f}, thr), 1u);
  EXPECT_EQ(apply_thresholds({1.0f, 4.0f}, {}), 1u);
  EXPECT_EQ(apply_thresholds({}, thr), std::nullopt);
}

TEST(SelectThresholdTest, HandComputed) {
  // positives 1..5, negatives 1.5 and 3.5.
  // t=1: P=5/7  t=2: 4/5 (neg 3.5 only... and 1.5 excluded) = 0.8  t=3: 3/4  t=4: 2/2 = 1.0 (R=0.4)
  const std::vector<float> pos{5, 3, 1, 4, 2};
  const std::vector<float> neg{1.5f, 3.5f};
  const auto any = select_threshold(pos, neg, 0.0);
  EXPECT_FLOAT_EQ(any.threshold, 4.0f);
  EXPECT_DOUBLE_EQ(any.precision, 1.0);
  EXPECT_DOUBLE_EQ(any.recall, 0.4);
  const auto r60 = select_threshold(pos, neg, 0.6);  // t in {1,2,3}: best precision at t=2
  EXPECT_FLOAT_EQ(r60.threshold, 2.0f);
  EXPECT_DOUBLE_EQ(r60.precision, 0.8);
  EXPECT_DOUBLE_EQ(r60.recall, 0.8);
  const auto all = select_threshold(pos, neg, 1.0);
  EXPECT_FLOAT_EQ(all.threshold, 1.0f);
  EXPECT_DOUBLE_EQ(all.precision, 5.0 / 7.0);
}

TEST(SelectThresholdTest, NoNegativesKeepsEverything) {
  const auto c = select_threshold({2, 1, 3}, {}, 0.5);
  EXPECT_FLOAT_EQ(c.threshold, 1.0f);
  EXPECT_DOUBLE_EQ(c.recall, 1.0);
}
