#include <gtest/gtest.h>

#include "gesture/gesture_filter.hpp"

namespace hv = hrc::vision;

TEST(GestureFilterTest, ColumnNormalise) {
  const auto cm = hv::column_normalise({{3, 1}, {1, 0}});
  EXPECT_DOUBLE_EQ(cm[0][0], 0.75);
  EXPECT_DOUBLE_EQ(cm[1][0], 0.25);
  EXPECT_DOUBLE_EQ(cm[0][1], 1.0);
  EXPECT_DOUBLE_EQ(cm[1][1], 0.0);
}

TEST(GestureFilterTest, Algorithm1HandComputed) {
  // 2 classes, N = 4, w_min = 0.2: dw = 0.2, weights 0.2, 0.4, 0.6, 0.8 (oldest -> newest).
  const std::vector<std::vector<double>> cm{{0.9, 0.3}, {0.1, 0.7}};
  const std::deque<std::size_t> buf{0, 0, 1, 1};
  const auto p = hv::GestureFilter::class_probabilities(cm, buf, 4, 0.2);
  // class 0: (0.9*0.2 + 0.9*0.4 + 0.3*0.6 + 0.3*0.8) / 4 = (0.18+0.36+0.18+0.24)/4 = 0.24
  // class 1: (0.1*0.2 + 0.1*0.4 + 0.7*0.6 + 0.7*0.8) / 4 = (0.02+0.04+0.42+0.56)/4 = 0.26
  EXPECT_NEAR(p[0], 0.24, 1e-12);
  EXPECT_NEAR(p[1], 0.26, 1e-12);
}

TEST(GestureFilterTest, PartialBufferAndDecision) {
  const std::vector<std::vector<double>> cm{{0.9, 0.3}, {0.1, 0.7}};
  hv::GestureFilter f(cm, 4, 0.2);
  EXPECT_EQ(f.decision(), 1u);  // before any push: the last class (NONE)
  const auto p = f.push(0);
  EXPECT_NEAR(p[0], 0.9 * 0.2 / 4, 1e-12);
  EXPECT_EQ(f.decision(), 0u);
  (void)f.push(0);
  (void)f.push(1);
  (void)f.push(1);
  EXPECT_EQ(f.decision(), 1u);  // matches the hand-computed 0.24 < 0.26
  (void)f.push(0);              // buffer now {0,1,1,0}
  // class 0: (0.9*0.2+0.3*0.4+0.3*0.6+0.9*0.8)/4 = 0.30; class 1: (0.02+0.28+0.42+0.08)/4 = 0.20
  EXPECT_EQ(f.decision(), 0u);
  f.reset();
  EXPECT_EQ(f.decision(), 1u);
}

TEST(GestureFilterTest, SingleOutlierIsSuppressed) {
  // 3 classes (A, B, NONE) with a confusion matrix that trusts A and B.
  const std::vector<std::vector<double>> cm{{0.95, 0.05, 0.1}, {0.03, 0.9, 0.1}, {0.02, 0.05, 0.8}};
  hv::GestureFilter f(cm, 10, 0.3);
  for (int i = 0; i < 10; ++i) (void)f.push(0);
  (void)f.push(1);  // one outlier
  EXPECT_EQ(f.decision(), 0u);
  EXPECT_THROW(hv::GestureFilter({}, 3, 0.1), std::invalid_argument);
}
