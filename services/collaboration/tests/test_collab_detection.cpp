// Trigger detection and progress estimation on generated GhostAR-protocol takes (seeded).
#include <gtest/gtest.h>

#include "core/eval_metrics.hpp"
#include "core/take_generator.hpp"

namespace hc = hrc::collaboration;

namespace {

struct Figures {
  double detected_pct, within_pct, mean_ms, progress_pct;
};

Figures run(const hc::GeneratorConfig& g, const hc::ModelConfig& cfg, double act_rate_hz = 0.0) {
  auto users = hc::generate_takes(g);
  EXPECT_TRUE(users.has_value());
  std::vector<hc::PairEval> pairs;
  for (auto& takes : *users)
    for (std::size_t i = 0; i < takes.size(); ++i)
      for (std::size_t j = 0; j < takes.size(); ++j) {
        if (i == j) continue;
        hc::Take act = takes[j];
        if (act_rate_hz > 0) act.clip = hc::resample(act.clip, act_rate_hz).value();
        auto r = hc::evaluate_pair(takes[i], act, cfg);
        EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
        if (r) pairs.push_back(std::move(*r));
      }
  const auto s = hc::summarize(pairs);
  return {s["triggers"]["detected_pct"].get<double>(), s["triggers"]["within_window_pct"].get<double>(),
          s["triggers"]["error_ms"]["mean"].get<double>(), s["progress"]["error_pct"]["mean"].get<double>()};
}

}  // namespace

TEST(DetectionTest, GeneratedTakesMeetTargets) {
  hc::GeneratorConfig g;
  g.users = 3;
  g.seed = 7;
  const auto f = run(g, hc::ModelConfig{});
  EXPECT_GE(f.detected_pct, 99.0);
  EXPECT_GE(f.within_pct, 97.0);
  EXPECT_LE(f.mean_ms, 300.0);
  EXPECT_LE(f.progress_pct, 5.0);
}

TEST(DetectionTest, RobustToPausesAndSpeedChanges) {
  hc::GeneratorConfig g;
  g.users = 2;
  g.seed = 11;
  g.pause_prob = 1.0;          // a pause in every rest and synchronize segment
  g.gesture_pause_prob = 0.5;  // and hesitations inside half of the gestures
  g.take_speed_sd = 0.3;       // doubled speed variation between takes
  const auto f = run(g, hc::ModelConfig{});
  EXPECT_GE(f.detected_pct, 97.0);
  EXPECT_LE(f.mean_ms, 400.0);
  EXPECT_LE(f.progress_pct, 7.0);
}

TEST(DetectionTest, ActingAtAnotherRateIsResampled) {
  hc::GeneratorConfig g;
  g.users = 1;
  g.seed = 3;
  const auto f = run(g, hc::ModelConfig{}, 60.0);  // authored at 90 Hz, acted at 60 Hz
  EXPECT_GE(f.detected_pct, 97.0);
  EXPECT_LE(f.progress_pct, 6.0);
}

TEST(DetectionTest, StillUserNeverTriggers) {
  hc::GeneratorConfig g;
  g.users = 1;
  auto users = hc::generate_takes(g).value();
  const auto& take = users[0][0];
  auto clip = take.clip;
  auto seq = hc::sequence_from_labels(clip, take.labels).value();
  const auto& g2 = seq.groups()[1];
  auto pg = hc::pca_project(clip, g2.begin, g2.end).value();
  hc::TriggerDetector det(pg.projection, pg.curve, hc::TriggerConfig{}, clip.rate_hz);
  const hc::Vec9 still = clip.frames[clip.index_at(take.labels.groups[1].start)].v;
  for (int k = 0; k < 900; ++k) EXPECT_FALSE(det.push(k / 90.0, still).has_value());
}

TEST(DetectionTest, ProgressFollowsTheGroupItself) {
  hc::GeneratorConfig g;
  g.users = 1;
  auto take = hc::generate_takes(g).value()[0][0];
  auto seq = hc::sequence_from_labels(take.clip, take.labels).value();
  for (const auto& grp : seq.groups()) {
    if (grp.type != hc::GroupType::Synchronize) continue;
    auto pg = hc::pca_project(take.clip, grp.begin, grp.end).value();
    hc::ProgressEstimator est(pg.projection, pg.curve, {});
    double worst = 0;
    for (std::size_t i = grp.begin; i < grp.end; ++i) {
      const double p = est.push(take.clip.frames[i].v);
      worst = std::max(worst, std::abs(p - static_cast<double>(i - grp.begin + 1) / static_cast<double>(grp.size())));
    }
    EXPECT_LT(worst, 0.05) << grp.name;
    EXPECT_NEAR(est.progress(), 1.0, 1e-9);
  }
}

TEST(GeneratorTest, IsDeterministicAndLabelled) {
  hc::GeneratorConfig g;
  g.users = 2;
  auto a = hc::generate_takes(g).value();
  auto b = hc::generate_takes(g).value();
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(a[0].size(), 4u);
  EXPECT_EQ(a[1][2].clip.frames[100].v, b[1][2].clip.frames[100].v);
  ASSERT_EQ(a[0][0].labels.groups.size(), 8u);  // G1..G6 + S1, S2
  EXPECT_NEAR(a[0][0].clip.rate_hz, 90.0, 1e-9);
  g.users = 0;
  EXPECT_FALSE(hc::generate_takes(g).has_value());
}
