#include <gtest/gtest.h>

#include <cmath>

#include "hrc/ml/metrics.hpp"

using hrc::ml::ConfusionMatrix;

namespace {

// Hand-computed case, truth x prediction:
//   A: 3 1 0     B: 0 2 1     C: 2 0 1
struct ThreeClassTest : testing::Test {
  ConfusionMatrix cm{{"A", "B", "C"}};
  void SetUp() override {
    cm.add(0, 0, 0.9); cm.add(0, 0, 0.8); cm.add(0, 0, 0.7);
    cm.add(0, 1, 0.6, 0.3);
    cm.add(1, 1, 0.95); cm.add(1, 1, 0.85);
    cm.add(1, 2, 0.5, 0.4);
    cm.add(2, 2, 0.99);
    cm.add(2, 0, 0.7, 0.2); cm.add(2, 0, 0.9, 0.1);
  }
};

}  // namespace

TEST_F(ThreeClassTest, AccuracyAndCounts) {
  const auto r = cm.report();
  EXPECT_EQ(r.total, 10u);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.6);
  EXPECT_EQ(cm.count(2, 0), 2u);
  EXPECT_EQ(r.per_class[0].tp, 3u);
  EXPECT_EQ(r.per_class[0].fp, 2u);
  EXPECT_EQ(r.per_class[0].fn, 1u);
  EXPECT_EQ(r.per_class[2].support, 3u);
}

TEST_F(ThreeClassTest, PrecisionRecallF1) {
  const auto r = cm.report();
  EXPECT_NEAR(r.per_class[0].precision, 0.6, 1e-12);
  EXPECT_NEAR(r.per_class[0].recall, 0.75, 1e-12);
  EXPECT_NEAR(r.per_class[0].f1, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.per_class[1].precision, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.per_class[1].recall, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.per_class[2].precision, 0.5, 1e-12);
  EXPECT_NEAR(r.per_class[2].recall, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.per_class[2].f1, 0.4, 1e-12);
  EXPECT_NEAR(r.macro_recall, (0.75 + 2.0 / 3.0 + 1.0 / 3.0) / 3.0, 1e-12);
  EXPECT_NEAR(r.mean_tp_rate, r.macro_recall, 1e-12);
  EXPECT_NEAR(r.macro_precision, (0.6 + 2.0 / 3.0 + 0.5) / 3.0, 1e-12);
  EXPECT_NEAR(r.macro_f1, (2.0 / 3.0 + 2.0 / 3.0 + 0.4) / 3.0, 1e-12);
}

TEST_F(ThreeClassTest, ConfidenceGroups) {
  const auto r = cm.report();
  EXPECT_NEAR(r.per_class[0].conf_tp.mean(), 0.8, 1e-12);
  EXPECT_NEAR(r.per_class[0].conf_tp.stddev(), std::sqrt(0.02 / 3.0), 1e-9);
  // FP of A: the two C samples predicted as A, confidences 0.7 and 0.9.
  EXPECT_NEAR(r.per_class[0].conf_fp.mean(), 0.8, 1e-12);
  // FN of C: true-class confidences 0.2 and 0.1.
  EXPECT_NEAR(r.per_class[2].conf_fn.mean(), 0.15, 1e-12);
  EXPECT_EQ(r.per_class[1].conf_fn.count, 1u);
}

TEST(ConfusionMatrixTest, RejectColumnWithoutSupportIsIgnoredInMacro) {
  ConfusionMatrix cm{{"A", "B", "none"}};
  cm.add(0, 0); cm.add(0, 2); cm.add(1, 1); cm.add(1, 1);
  const auto r = cm.report();
  EXPECT_DOUBLE_EQ(r.accuracy, 0.75);
  EXPECT_DOUBLE_EQ(r.mean_tp_rate, (0.5 + 1.0) / 2.0);
}

TEST(ConfusionMatrixTest, AddProbsUsesArgmax) {
  ConfusionMatrix cm{{"A", "B"}};
  cm.add_probs(0, {0.2f, 0.8f});
  const auto r = cm.report();
  EXPECT_EQ(cm.count(0, 1), 1u);
  EXPECT_NEAR(r.per_class[1].conf_fp.mean(), 0.8, 1e-6);
  EXPECT_NEAR(r.per_class[0].conf_fn.mean(), 0.2, 1e-6);
  EXPECT_THROW(cm.add(2, 0), std::out_of_range);
}

TEST(ConfusionMatrixTest, EmptyIsZero) {
  ConfusionMatrix cm{{"A"}};
  const auto r = cm.report();
  EXPECT_EQ(r.total, 0u);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.0);
}
