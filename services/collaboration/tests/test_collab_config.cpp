// Reading the core's parameters from a service configuration (model_config.hpp): values, ranges,
// and error messages that name the field and the allowed range.
#include <gtest/gtest.h>

#include "model_config.hpp"

namespace hc = hrc::collaboration;

namespace {

struct Read {
  hc::ModelConfig model;
  hrc::Status status;
};

Read read_yaml(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  auto r = hrc::config::Reader::from_string(yaml, "test.yaml", overrides);
  EXPECT_TRUE(r) << r.error().message;
  Read out;
  hc::read_model_config(*r, "collaboration.model", out.model);
  out.status = r->finish();
  return out;
}

/// collaboration.model.<key>: `good` reads as `value`, absent reads as 0 (off), `bad` is refused
/// with a message naming the key.
void expect_off_by_default_and_range_checked(const std::string& key, const std::string& good, double value,
                                             const std::string& bad, double hc::TriggerConfig::*field) {
  const auto r = read_yaml("collaboration:\n  model:\n    " + key + ": " + good + "\n");
  ASSERT_TRUE(r.status) << r.status.error().message;
  EXPECT_DOUBLE_EQ(r.model.trigger.*field, value);
  EXPECT_DOUBLE_EQ(read_yaml("collaboration:\n  model: {}\n").model.trigger.*field, 0.0);
  const auto refused = read_yaml("collaboration:\n  model:\n    " + key + ": " + bad + "\n");
  ASSERT_FALSE(refused.status);
  EXPECT_NE(refused.status.error().message.find("collaboration.model." + key), std::string::npos)
      << refused.status.error().message;
}

}  // namespace

TEST(ModelConfigTest, ReadsEveryTriggerKeyIncludingMaxSpeedup) {
  const auto r = read_yaml(
      "collaboration:\n  model:\n    a: 0.6\n    confirm_s: 0.2\n    min_duration_ratio: 0.0\n"
      "    max_speedup: 2\n    threshold: absolute\n    confirm: spring\n");
  ASSERT_TRUE(r.status) << r.status.error().message;
  EXPECT_DOUBLE_EQ(r.model.trigger.a, 0.6);
  EXPECT_DOUBLE_EQ(r.model.trigger.confirm_s, 0.2);
  EXPECT_DOUBLE_EQ(r.model.trigger.min_duration_ratio, 0.0);
  EXPECT_EQ(r.model.trigger.max_speedup, 2);
  EXPECT_EQ(r.model.trigger.threshold, hc::ThresholdMode::Absolute);
  EXPECT_EQ(r.model.trigger.confirm, hc::ConfirmMode::Spring);
}

TEST(ModelConfigTest, AbsentKeysKeepTheDefaults) {
  const auto r = read_yaml("collaboration:\n  model: {}\n");
  ASSERT_TRUE(r.status) << r.status.error().message;
  EXPECT_EQ(r.model.trigger.max_speedup, 0);
  EXPECT_DOUBLE_EQ(r.model.trigger.a, hc::TriggerConfig{}.a);
}

TEST(ModelConfigTest, MaxSpeedupOutOfRangeOrNotAnIntegerNamesFieldAndRange) {
  for (const char* bad : {"11", "-1", "2.5", "fast"}) {
    const auto r = read_yaml("collaboration:\n  model:\n    max_speedup: 1\n",
                             {std::string("collaboration.model.max_speedup=") + bad});
    ASSERT_FALSE(r.status) << bad;
    const auto& m = r.status.error().message;
    EXPECT_NE(m.find("collaboration.model.max_speedup"), std::string::npos) << m;
    EXPECT_NE(m.find("0..10"), std::string::npos) << m;
  }
}

TEST(ModelConfigTest, OtherRangeErrorsNameTheirField) {
  const auto r = read_yaml("collaboration:\n  model:\n    a: 0\n    tail_fraction: 2\n");
  ASSERT_FALSE(r.status);
  EXPECT_NE(r.status.error().message.find("collaboration.model.a"), std::string::npos) << r.status.error().message;
  EXPECT_NE(r.status.error().message.find("collaboration.model.tail_fraction"), std::string::npos);
}

TEST(ModelConfigTest, ExpectedTimeAcceptanceIsReadAndItsScoreValidated) {
  const auto r = read_yaml("collaboration:\n  model:\n    expect_max_score: 1.3\n    expect_tolerance: 0.2\n    expect_cycles: 1\n");
  ASSERT_TRUE(r.status) << r.status.error().message;
  EXPECT_DOUBLE_EQ(r.model.trigger.expect_max_score, 1.3);
  EXPECT_DOUBLE_EQ(r.model.trigger.expect_tolerance, 0.2);
  EXPECT_EQ(r.model.trigger.expect_cycles, 1);
  EXPECT_DOUBLE_EQ(read_yaml("collaboration:\n  model: {}\n").model.trigger.expect_max_score, 0.0);  // off
  // 1.0 is inside the reader's [0, 10] but not a valid level: the core's check names the field.
  const auto bad = read_yaml("collaboration:\n  model:\n    expect_max_score: 1.0\n");
  ASSERT_FALSE(bad.status);
  EXPECT_NE(bad.status.error().message.find("expect_max_score must be 0 (off) or in (1, 10]"), std::string::npos)
      << bad.status.error().message;
  const auto wide = read_yaml("collaboration:\n  model:\n    expect_tolerance: 0.7\n");
  ASSERT_FALSE(wide.status);
  EXPECT_NE(wide.status.error().message.find("collaboration.model.expect_tolerance"), std::string::npos)
      << wide.status.error().message;
}

TEST(ModelConfigTest, TrackingLossKeysAreReadAndTheRawPolicyIsNotOffered) {
  const auto r = read_yaml("collaboration:\n  model:\n    max_gap_s: 1.5\n    gap_policy: hold\n");
  ASSERT_TRUE(r.status) << r.status.error().message;
  EXPECT_DOUBLE_EQ(r.model.max_gap_s, 1.5);
  EXPECT_EQ(r.model.gap_policy, hc::GapPolicy::Hold);
  const auto def = read_yaml("collaboration:\n  model: {}\n");
  EXPECT_DOUBLE_EQ(def.model.max_gap_s, 0.5);
  EXPECT_EQ(def.model.gap_policy, hc::GapPolicy::Bridge);
  // raw (untracked frames into DTW) exists for evaluation only; a cell cannot be configured with it.
  const auto raw = read_yaml("collaboration:\n  model:\n    gap_policy: raw\n");
  ASSERT_FALSE(raw.status);
  EXPECT_NE(raw.status.error().message.find("collaboration.model.gap_policy"), std::string::npos) << raw.status.error().message;
  const auto far = read_yaml("collaboration:\n  model:\n    max_gap_s: 20\n");
  ASSERT_FALSE(far.status);
  EXPECT_NE(far.status.error().message.find("collaboration.model.max_gap_s"), std::string::npos) << far.status.error().message;
}

TEST(ModelConfigTest, ConfirmScoreReferenceIsReadAndRangeChecked) {
  expect_off_by_default_and_range_checked("confirm_score_ref", "0.8", 0.8, "1.5", &hc::TriggerConfig::confirm_score_ref);
}

TEST(ModelConfigTest, SpatialCheckIsReadAndRangeChecked) {
  expect_off_by_default_and_range_checked("spatial_check", "4", 4.0, "11", &hc::TriggerConfig::spatial_check);
}

TEST(ModelConfigTest, OutOfPlaneGateIsReadAndRangeChecked) {
  expect_off_by_default_and_range_checked("plane_max_out", "0.3", 0.3, "1.2", &hc::TriggerConfig::plane_max_out);
  EXPECT_TRUE(read_yaml("collaboration:\n  model:\n    plane_max_out: 0.3\n").model.trigger.plane_relative);
}
