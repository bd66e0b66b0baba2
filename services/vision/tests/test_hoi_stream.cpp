// Evaluation of the grasp window: recordings, window lists, fixed-seed orders, back-to-back
// streams and switch latency (hand-computed cases), and the eval options' error messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "hoi/grasp_stream.hpp"

namespace hv = hrc::vision;

namespace {

using Rows = std::vector<std::vector<float>>;

// Two recordings of three frames: A (object 0) then B (object 1), each frame sure of its object.
const Rows kLogits = {{2, 0}, {2, 0}, {2, 0}, {0, 2}, {0, 2}, {0, 2}};
const std::vector<int> kLabel = {0, 0, 0, 1, 1, 1};
const std::vector<hv::Recording> kRecs = {{0, 3}, {3, 6}};

void expect_recordings(const std::vector<hv::Recording>& got, const std::vector<hv::Recording>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].begin, want[i].begin) << i;
    EXPECT_EQ(got[i].end, want[i].end) << i;
  }
}

}  // namespace

TEST(GraspStreamTest, RecordingsAreRunsOfEqualIds) {
  expect_recordings(hv::split_recordings({"a", "a", "b", "a"}), {{0, 2}, {2, 3}, {3, 4}});
  expect_recordings(hv::split_recordings({}), {});
}

TEST(GraspStreamTest, WindowListParsed) {
  EXPECT_EQ(hv::parse_windows("1,5,10", "--vote"), (std::vector<hv::GraspWindow>{1, 5, 10}));
  EXPECT_EQ(hv::parse_windows("10", "--vote"), (std::vector<hv::GraspWindow>{10}));
  EXPECT_EQ(hv::parse_windows("100", "--vote"), (std::vector<hv::GraspWindow>{100}));
  const auto mixed = hv::parse_windows("15,e0.1,e1", "--vote");
  ASSERT_EQ(mixed.size(), 3u);
  EXPECT_EQ(mixed[0], hv::GraspWindow(15));
  EXPECT_TRUE(mixed[1].is_exponential());
  EXPECT_DOUBLE_EQ(mixed[1].alpha, 0.1);
  EXPECT_EQ(mixed[1].name(), "e0.1");
  EXPECT_DOUBLE_EQ(mixed[2].alpha, 1.0);
  for (const std::string bad : {"", "0", "101", "5,5", "a", "1,,2", "-3", "1.5", "1,", "99999999999", "e0", "e1.5",
                                "e", "e-0.1", "ex", "e0.1,e0.1", "e0.1x"}) {
    try {
      (void)hv::parse_windows(bad, "--vote");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("--vote '" + bad + "'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("1..100"), std::string::npos) << msg;
    }
  }
}

TEST(GraspStreamTest, FixedSeedOrderIsAPermutation) {
  const auto a = hv::shuffled_order(12, 1);
  EXPECT_EQ(a, hv::shuffled_order(12, 1));
  EXPECT_NE(a, hv::shuffled_order(12, 2));
  auto sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_TRUE(hv::shuffled_order(0, 1).empty());
  EXPECT_EQ(hv::shuffled_order(1, 7), (std::vector<std::size_t>{0}));
}

TEST(GraspStreamTest, MedianHandComputed) {
  EXPECT_DOUBLE_EQ(hv::median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(hv::median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(hv::median({}), 0.0);
}

TEST(GraspStreamTest, SingleFramesSwitchAtOnce) {
  const auto s = hv::play_stream(kLogits, kLabel, kRecs, {0, 1}, 1, {});
  EXPECT_EQ(s.frames, 6u);
  EXPECT_EQ(s.argmax_correct, 6u);
  EXPECT_EQ(s.switches, 1u);
  EXPECT_EQ(s.argmax_latency, (std::vector<double>{0}));
}

TEST(GraspStreamTest, WindowCarriesThePreviousObjectOverTheSwitch) {
  // window 3 over A then B: B's frame 0 averages {2,0},{2,0},{0,2} = {4/3, 2/3} (still A, wrong);
  // frame 1 {2/3, 4/3} is B: latency 1, 5 of 6 frames right.
  const auto s = hv::play_stream(kLogits, kLabel, kRecs, {0, 1}, 3, {});
  EXPECT_EQ(s.argmax_correct, 5u);
  EXPECT_EQ(s.argmax_latency, (std::vector<double>{1}));
  EXPECT_EQ(s.argmax_never, 0u);
  // empty thresholds accept every arg-max
  EXPECT_EQ(s.thresholded_correct, 5u);
  EXPECT_EQ(s.thresholded_latency, (std::vector<double>{1}));
  // the other order is symmetric
  const auto r = hv::play_stream(kLogits, kLabel, kRecs, {1, 0}, 3, {});
  EXPECT_EQ(r.argmax_correct, 5u);
  EXPECT_EQ(r.argmax_latency, (std::vector<double>{1}));
}

TEST(GraspStreamTest, ThresholdsDelayTheAnswer) {
  // thresholds 1.5: B's frame 1 has the window mean {2/3, 4/3}, arg-max B but 4/3 < 1.5: "none";
  // frame 2's mean is {0, 2}: accepted.
  const auto s = hv::play_stream(kLogits, kLabel, kRecs, {0, 1}, 3, {1.5f, 1.5f});
  EXPECT_EQ(s.argmax_correct, 5u);
  EXPECT_EQ(s.thresholded_correct, 4u);  // A: 3 (logit 2), B: frame 2 only
  EXPECT_EQ(s.thresholded_latency, (std::vector<double>{2}));
}

TEST(GraspStreamTest, ResetEachRecordingIsTheWithinRecordingFigure) {
  const auto s = hv::play_stream(kLogits, kLabel, kRecs, {0, 1}, 3, {}, true);
  EXPECT_EQ(s.argmax_correct, 6u);
  EXPECT_EQ(s.argmax_latency, (std::vector<double>{0}));
}

TEST(GraspStreamTest, SameObjectIsNoSwitchAndUnansweredSwitchesCounted) {
  // A, A' (object 0 again), C (object 1, one frame that still says 0)
  const Rows logits = {{2, 0}, {2, 0}, {1, 0}};
  const std::vector<int> label = {0, 0, 1};
  const std::vector<hv::Recording> recs = {{0, 1}, {1, 2}, {2, 3}};
  const auto s = hv::play_stream(logits, label, recs, {0, 1, 2}, 1, {});
  EXPECT_EQ(s.switches, 1u);
  EXPECT_TRUE(s.argmax_latency.empty());
  EXPECT_EQ(s.argmax_never, 1u);
  EXPECT_EQ(s.thresholded_never, 1u);
  EXPECT_EQ(s.argmax_correct, 2u);
}

TEST(GraspStreamTest, PooledStreamsAddUp) {
  auto a = hv::play_stream(kLogits, kLabel, kRecs, {0, 1}, 3, {});
  a.add(hv::play_stream(kLogits, kLabel, kRecs, {1, 0}, 1, {}));
  EXPECT_EQ(a.frames, 12u);
  EXPECT_EQ(a.argmax_correct, 11u);
  EXPECT_EQ(a.switches, 2u);
  EXPECT_EQ(a.argmax_latency, (std::vector<double>{1, 0}));
  EXPECT_DOUBLE_EQ(hv::median(a.argmax_latency), 0.5);
}

TEST(GraspStreamTest, ProbsWindowAveragesTheSoftmax) {
  // two sure frames that disagree: the mean softmax is (1/2, 1/2), its log -0.693 for both classes
  // (the logit mean would be -10 for both, far below a log-probability threshold)
  hv::GraspSmoother p(2, hv::GraspWindowMean::probs);
  (void)p.push({0.f, -20.f});
  const auto m = p.push({-20.f, 0.f});
  EXPECT_NEAR(m[0], std::log(0.5f), 1e-5);
  EXPECT_NEAR(m[1], std::log(0.5f), 1e-5);
  // one frame of log-probabilities (an ensemble's logits) passes through unchanged
  hv::GraspSmoother one(5, hv::GraspWindowMean::probs);
  const auto r = one.push({std::log(0.7f), std::log(0.3f)});
  EXPECT_NEAR(r[0], std::log(0.7f), 1e-5);
  EXPECT_NEAR(r[1], std::log(0.3f), 1e-5);
  EXPECT_EQ(hv::parse_window_mean("probs", "--window-mean"), hv::GraspWindowMean::probs);
  EXPECT_EQ(hv::parse_window_mean("logits", "--window-mean"), hv::GraspWindowMean::logits);
  try {
    (void)hv::parse_window_mean("mean", "--window-mean");
    ADD_FAILURE() << "accepted 'mean'";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--window-mean 'mean': expected logits or probs");
  }
}

TEST(GraspStreamTest, ProbsWindowBoundsAConfidentOutlier) {
  // three frames (0.7, 0.3) and one sure wrong frame (1e-6, 1): over 4 frames the logit mean is
  // (-3.72, -0.90), wrong; the softmax mean (0.525, 0.475) is right.
  const float a = std::log(0.7f), b = std::log(0.3f), out = std::log(1e-6f);
  const Rows logits = {{a, b}, {a, b}, {a, b}, {out, 0.f}};
  const std::vector<int> label = {0, 0, 0, 0};
  EXPECT_EQ(hv::play_stream(logits, label, {{0, 4}}, {0}, 4, {}).argmax_correct, 3u);
  EXPECT_EQ(hv::play_stream(logits, label, {{0, 4}}, {0}, 4, {}, false, hv::GraspWindowMean::probs).argmax_correct, 4u);
}

TEST(GraspStreamTest, UnknownOrMixedRecordingsRefused) {
  EXPECT_THROW((void)hv::play_stream({{1, 0}}, {-1}, {{0, 1}}, {0}, 1, {}), std::invalid_argument);
  EXPECT_THROW((void)hv::play_stream({{1, 0}, {1, 0}}, {0, 1}, {{0, 2}}, {0}, 1, {}), std::invalid_argument);
}

#ifdef HRC_HOI_BIN
#include "run_hoi.hpp"

using hrc::vision::test::run_hoi;

TEST(HoiCliTest, WindowAndStreamOptionErrorsNameTheOption) {
  // checked before the model is loaded: the (missing) model directory is never reached
  const std::string base = "eval --model /nonexistent --test /nonexistent ";
  hrc::vision::test::expect_cli_errors(base, {
      {"--vote 0", "--vote '0'"},
      {"--vote 5,5", "given twice"},
      {"--vote 1 5", "--vote takes one comma-separated list"},
      {"--vote 101", "1..100"},
      {"--vote 15,e2", "0 < alpha <= 1"},
      {"--vote e0.1,e0.1", "given twice"},
      {"--stream-orders -1", "--stream-orders '-1': expected a whole number in 0..1000"},
      {"--stream-seed x", "--stream-seed 'x'"},
      {"--fps 0", "--fps '0': expected frames per second"},
      {"--fps 12hz", "--fps '12hz'"},
      {"--window-mean median", "--window-mean 'median': expected logits or probs"},
  });
}

TEST(HoiCliTest, HelpDescribesTheWindowOptions) {
  const auto [code, out] = run_hoi("--help");
  EXPECT_EQ(code, 0);
  for (const char* opt : {"--vote N|e<alpha>[,...]", "hoi.window_alpha", "--window-mean logits|probs", "--stream-orders", "--stream-seed", "--fps", "switch"})
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
}
#endif
