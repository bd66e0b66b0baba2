// Trigger detection and progress estimation: generated GhostAR-protocol takes (seeded), several
// templates, progress smoothing, the slope constraint, velocity features and time-scaled templates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "core/trigger_score_sampler.hpp"
#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using namespace hrc::collaboration::trigger_fixtures;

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

namespace {
std::vector<std::optional<hc::Detection>> feed(hc::TriggerDetector& det) {
  // far, far, then template B exactly ((0,0), (0,1), (0,2)), then far again; 10 Hz.
  const std::vector<hc::Vec9> s{at(10, 10), at(10, 10), at(0, 0), at(0, 1), at(0, 2), at(10, 10)};
  std::vector<std::optional<hc::Detection>> out;
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(det.push(0.1 * static_cast<double>(i), s[i]));
  return out;
}
}  // namespace

TEST(MultiTemplateTest, FiresOnTheBestMatchingTemplate) {
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {0, 1}, {0, 2}};
  // eps = 0.3 * 3 = 0.9. Template A alone: any alignment must match (2,0) to a stream frame, the
  // nearest is (0,0) at distance 2 > eps, so it never fires. Template B: d = 3 at (0,0), 1 at (0,1)
  // ((0,2) matched to (0,1)), 0 at (0,2); confirm 0 s fires at once, so only at (0,2).
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  hc::TriggerDetector only_a(first_two(), a, c, 10.0);
  for (const auto& d : feed(only_a)) EXPECT_FALSE(d.has_value());
  for (int order = 0; order < 2; ++order) {
    hc::TriggerDetector both(first_two(), order == 0 ? std::vector<std::vector<hc::Vec2>>{a, b}
                                                     : std::vector<std::vector<hc::Vec2>>{b, a},
                             c, 10.0);
    EXPECT_EQ(both.template_count(), 2u);
    const auto dets = feed(both);
    ASSERT_TRUE(dets[4].has_value()) << "order " << order;  // at (0, 2), distance min(d_A, d_B) = d_B = 0
    EXPECT_DOUBLE_EQ(dets[4]->distance, 0.0);
    EXPECT_NEAR(dets[4]->match_start, 0.2, 1e-12);
    EXPECT_EQ(both.best_template(), order == 0 ? 1u : 0u);
    for (std::size_t i = 0; i < dets.size(); ++i)
      if (i != 4) { EXPECT_FALSE(dets[i].has_value()) << i; }
  }
}

namespace {
// Times of the TriggerFired events of a model of `task` acting with frames f at 90 Hz.
std::vector<double> fired(const hc::AuthoredTask& task, const std::vector<hc::Vec9>& f) {
  auto model = hc::CollaborationModel::create(task, {});
  EXPECT_TRUE(model) << model.error().message;
  std::vector<double> out;
  for (std::size_t i = 0; model && i < f.size(); ++i)
    for (const auto& e : model->push(hc::MotionFrame{static_cast<double>(i) / 90.0, f[i]}))
      if (const auto* t = std::get_if<hc::TriggerFired>(&e)) out.push_back(t->time);
  return out;
}
}  // namespace

TEST(MultiTemplateTest, TriggerGroupExamplesAreFurtherTemplatesOfTheModel) {
  // Authored: the upper semicircle (frames 20..79 of the clip) as a Trigger group. The user then
  // performs the lower one. Its mean distance to the group (about 0.38 m per frame) is far above
  // a x spread (0.8 x 0.23 m), so the group alone never fires; recorded as an example of the
  // group, it fires within 0.2 s of the end of the gesture (frame 40 + 59), and the authored
  // performance still fires as well.
  hc::AuthoredTask task;
  task.name = "examples";
  task.clip.rate_hz = 90.0;
  const auto up = semicircle_frames(1.0, 20), down = semicircle_frames(-1.0, 40);
  for (std::size_t i = 0; i < up.size(); ++i) task.clip.frames.push_back({static_cast<double>(i) / 90.0, up[i]});
  task.robots.emplace_back("arm");
  ASSERT_TRUE(task.robots[0].add_group({"arc", hc::GroupType::Trigger, 20, 80}, task.clip.size()));
  EXPECT_TRUE(fired(task, down).empty());
  ASSERT_EQ(fired(task, semicircle_frames(1.0, 40)).size(), 1u);
  const auto example = semicircle_frames(-1.0, 0);
  ASSERT_TRUE(task.robots[0].add_example(0, example, task.clip.rate_hz));
  const auto with = fired(task, down);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_NEAR(with[0], 99.0 / 90.0, 0.2);
  EXPECT_EQ(fired(task, semicircle_frames(1.0, 40)).size(), 1u);
}

TEST(TriggerScoreTest, SaysHowNearTheAwaitedGestureIsAndDipsBelowItsLevelWhenItFires) {
  // The task of the test above (Empty 0..19, Trigger "arc" 20..79, Empty): while the first Empty
  // group runs, "arc" is watched ahead. The user holds the start pose for 40 frames, then performs
  // the upper semicircle: the score falls below 1 before the firing, after which no Trigger group
  // is awaited. The lower semicircle never comes below 1.
  hc::AuthoredTask task;
  task.name = "score";
  task.clip.rate_hz = 90.0;
  const auto up = semicircle_frames(1.0, 20);
  for (std::size_t i = 0; i < up.size(); ++i) task.clip.frames.push_back({static_cast<double>(i) / 90.0, up[i]});
  task.robots.emplace_back("arm");
  ASSERT_TRUE(task.robots[0].add_group({"arc", hc::GroupType::Trigger, 20, 80}, task.clip.size()));

  for (const double side : {1.0, -1.0}) {
    auto model = hc::CollaborationModel::create(task, {}).value();
    EXPECT_FALSE(model.trigger_score(0).has_value()) << "no frame yet";
    EXPECT_FALSE(model.trigger_score(1).has_value()) << "no robot 1";
    const auto f = semicircle_frames(side, 40);
    double before_gesture = hc::kInf, before_firing = hc::kInf;
    std::optional<std::size_t> fired_at;
    for (std::size_t i = 0; i < f.size() && !fired_at; ++i) {
      const auto ev = model.push(hc::MotionFrame{static_cast<double>(i) / 90.0, f[i]});
      if (std::any_of(ev.begin(), ev.end(), [](const hc::Event& e) { return std::holds_alternative<hc::TriggerFired>(e); })) {
        fired_at = i;
        break;
      }
      const auto sc = model.trigger_score(0);
      ASSERT_TRUE(sc.has_value()) << i;
      EXPECT_EQ(sc->group, 1u);
      EXPECT_EQ(sc->name, "arc");
      EXPECT_DOUBLE_EQ(sc->level, 1.0);
      if (i == 0) { EXPECT_TRUE(sc->ahead) << "the robot starts in the Empty group before it"; }
      EXPECT_TRUE(std::isfinite(sc->score)) << i;
      (i < 40 ? before_gesture : before_firing) = std::min(i < 40 ? before_gesture : before_firing, sc->score);
    }
    EXPECT_GT(before_gesture, 1.0) << "holding the start pose is not the gesture";
    if (side > 0) {
      ASSERT_TRUE(fired_at.has_value());
      EXPECT_LT(before_firing, 1.0) << "it fires at a minimum below the level";
      EXPECT_FALSE(model.trigger_score(0).has_value()) << "after the firing no Trigger group is awaited";
    } else {
      EXPECT_FALSE(fired_at.has_value());
      EXPECT_GT(before_firing, 1.0) << "the lower semicircle is far from the group";
    }
  }
}

TEST(TriggerScoreTest, TheSamplerKeepsEachWindowsLowestScoreAndFlushesAGroupThatEnds) {
  // 10 Hz, frames every 0.05 s. Group 1: 3, 2, 2.5 -> at 0.10 s the window's lowest, 2. Then 0.8 at
  // 0.15 s and the group fires (no group awaited at 0.20 s): the 0.8 comes out at once. Group 2:
  // 5 at 0.25, 4 at 0.30, then group 3 is awaited at 0.35 s: group 2's window (4) comes out at
  // once, and group 3's window starts with its own score.
  auto at = [](std::size_t group, double score) { return hc::TriggerScore{group, "g" + std::to_string(group), score, 1.0, false}; };
  hc::TriggerScoreSampler sampler(10.0);
  EXPECT_FALSE(sampler.add(0.00, at(1, 3.0)));
  EXPECT_FALSE(sampler.add(0.05, at(1, 2.0)));
  auto s = sampler.add(0.10, at(1, 2.5));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->group, 1u);
  EXPECT_DOUBLE_EQ(s->score, 2.0);
  EXPECT_FALSE(sampler.add(0.15, at(1, 0.8)));
  s = sampler.add(0.20, std::nullopt);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->score, 0.8);
  EXPECT_FALSE(sampler.add(0.22, std::nullopt));
  EXPECT_FALSE(sampler.add(0.25, at(2, 5.0)));
  EXPECT_FALSE(sampler.add(0.30, at(2, 4.0)));
  s = sampler.add(0.35, at(3, 7.0));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->group, 2u);
  EXPECT_EQ(s->name, "g2");
  EXPECT_DOUBLE_EQ(s->score, 4.0);
  s = sampler.add(0.45, at(3, 6.0));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->group, 3u);
  EXPECT_DOUBLE_EQ(s->score, 6.0);
  sampler.reset();
  EXPECT_FALSE(sampler.add(0.50, at(3, 1.0))) << "a new window after reset";
}

TEST(MultiTemplateTest, AddedTemplateUsesItsOwnEpsFactor) {
  // Stream: far, far, then template B shifted by (0, 0.2), then far. Every template point is at
  // least 0.2 from every stream frame, so d_B >= 0.6, reached at (0, 2.2) (diagonal path). At
  // (0, 1.2) d_B = 0.2 + 0.2 + 0.8 = 1.2. eps = 0.3 x 3 = 0.9: with factor 1 the score at (0, 2.2)
  // is 0.67 and it fires there only; with factor 0.5 (eps 0.45) it is 1.33 and never fires.
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {0, 1}, {0, 2}};
  const std::vector<hc::Vec9> s{at(10, 10), at(10, 10), at(0, 0.2), at(0, 1.2), at(0, 2.2), at(10, 10)};
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  for (double factor : {1.0, 0.5}) {
    hc::TriggerDetector det(first_two(), a, c, 10.0);
    det.add_template(b, factor);
    ASSERT_EQ(det.template_count(), 2u);
    EXPECT_NEAR(det.tail_limit(1), factor * det.tail_limit(0), 1e-12);  // same length: the factor alone
    EXPECT_EQ(det.adapted_count(), 0u);                                  // it counts as authored
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto d = det.push(0.1 * static_cast<double>(i), s[i]);
      if (i == 3) { EXPECT_NEAR(det.last_score(), 1.2 / (0.9 * factor), 1e-12); }
      const bool fires = factor == 1.0 && i == 4;
      ASSERT_EQ(d.has_value(), fires) << "factor " << factor << " frame " << i;
      if (fires) {
        EXPECT_NEAR(d->distance, 0.6, 1e-12);
        EXPECT_NEAR(d->score, 0.6 / 0.9, 1e-12);  // the firing carries its template's score
        EXPECT_EQ(det.best_template(), 1u);
      }
    }
  }
}

TEST(MultiTemplateTest, ATemplateInItsOwnPlaneSeesMotionTheDetectorsPlaneCannot) {
  // The detector's plane keeps coordinates 0 and 1; the stream moves coordinate 3 along
  // (0, 1, 2) while 0 and 1 stay at 5. A template (0, 1, 2) along coordinate 3, in a plane of its
  // own (coordinates 3 and 4), matches it exactly: d = 0 at the third moving frame. The same
  // curve added in the detector's plane sees (5, 5) three times: local costs >= 5.4, far above
  // eps = 0.3 x 3 = 0.9, so it never fires.
  hc::PcaProjection own;
  own.p(0, 3) = own.p(1, 4) = 1.0;
  own.spread = 1.0;
  auto frame = [](double c01, double c3) {
    hc::Vec9 v = hc::Vec9::Zero();
    v(0) = v(1) = c01;
    v(3) = c3;
    return v;
  };
  const std::vector<hc::Vec9> s{frame(10, 10), frame(5, 0), frame(5, 1), frame(5, 2), frame(10, 10), frame(10, 10)};
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {1, 0}, {2, 0}};
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  for (bool own_plane : {true, false}) {
    hc::TriggerDetector det(first_two(), a, c, 10.0);
    if (own_plane) det.add_template(own, b, 1.0);
    else det.add_template(b, 1.0);
    ASSERT_EQ(det.template_count(), 2u);
    EXPECT_EQ(det.adapted_count(), 0u);  // it counts as authored
    std::size_t fired = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto d = det.push(0.1 * static_cast<double>(i), s[i]);
      if (i == 3) { EXPECT_EQ(det.last_score() < 1e-12, own_plane) << det.last_score(); }
      if (!d) continue;
      ++fired;
      EXPECT_NEAR(d->distance, 0.0, 1e-12);
      EXPECT_EQ(det.best_template(), 1u);
    }
    EXPECT_EQ(fired, own_plane ? 1u : 0u) << (own_plane ? "own plane" : "the detector's plane");
  }
}

TEST(MultiTemplateTest, ATemplateInItsOwnPlaneScoresAsADetectorBuiltOnThatPlane) {
  // With velocity features (lag 2): the own-plane template's projected frames, velocities, eps and
  // velocity weight must be those of a detector built on its projection alone. The detector's own
  // template never comes close (its plane sees (5, 5)), so the score is the own-plane one's.
  hc::PcaProjection own;
  own.p(0, 3) = own.p(1, 4) = 1.0;
  own.spread = 0.8;
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  c.velocity_weight = 1.0;
  c.velocity_lag = 2;
  const std::vector<hc::Vec2> a{{0, 0}, {1, 0}, {2, 0}}, b{{0, 0}, {0.5, 0.2}, {1.5, 0.1}, {2, 0}, {2.2, 0.3}};
  hc::TriggerDetector alone(own, b, c, 10.0);
  hc::TriggerDetector both(first_two(), a, c, 10.0);
  both.add_template(own, b, 1.0);
  for (int i = 0; i < 12; ++i) {
    hc::Vec9 v = hc::Vec9::Zero();
    v(0) = v(1) = 5.0;
    v(3) = 0.3 * i;
    v(4) = 0.1 * std::sin(i);
    const double t = 0.1 * i;
    const bool fired_alone = alone.push(t, v).has_value(), fired_both = both.push(t, v).has_value();
    EXPECT_NEAR(both.last_score(), alone.last_score(), 1e-9) << "frame " << i;
    EXPECT_EQ(fired_both, fired_alone) << "frame " << i;
  }
}

TEST(MultiTemplateTest, TheSpatialReferenceIsHowFarThePerformancesLieFromOneAnother) {
  // Two 9-D performances 0.1 apart in coordinate 8 all along (10 samples): the DTW path is the
  // diagonal, cost 10 x 0.1, normalised by 10 + 10: 0.05. A third one, 0.3 from the first: its
  // nearest sibling is the second (0.2 away, 0.1), so the reference becomes 0.1.
  std::vector<hc::Vec9> p0, p1, p2;
  for (int i = 0; i < 10; ++i) {
    hc::Vec9 v = hc::Vec9::Zero();
    v(6) = 0.05 * i;
    p0.push_back(v);
    v(8) = 0.1;
    p1.push_back(v);
    v(8) = 0.3;
    p2.push_back(v);
  }
  hc::TriggerConfig c = exact_config();
  hc::TriggerDetector det(first_two(), std::vector<hc::Vec2>{{0, 0}, {1, 0}, {2, 0}}, c, 10.0);
  det.set_spatial_check({p0, p1}, 2.0);
  EXPECT_NEAR(det.spatial_reference(), 0.05, 1e-12);
  det.set_spatial_check({p0, p1, p2}, 2.0);
  EXPECT_NEAR(det.spatial_reference(), 0.1, 1e-12);
  det.set_spatial_check({p0}, 2.0);  // one performance: nothing to compare, off
  EXPECT_EQ(det.spatial_reference(), 0.0);
  det.set_spatial_check({p0, p1}, 0.0);  // factor 0: off
  EXPECT_EQ(det.spatial_reference(), 0.0);
  // Performances q0 (the curve in coordinates 0, 1) and q1 (0.1 off in coordinate 8). A stream that
  // matches the curve exactly in the plane fires when it also lies where the performances do, and
  // never when it is 1 m off in coordinate 8 (0.45 from q1, above 2 x 0.05); that match is
  // reported as the spatial gate's.
  const std::vector<hc::Vec9> q0{at(0, 0), at(1, 0), at(2, 0)};
  std::vector<hc::Vec9> q1 = q0;
  for (auto& v : q1) v(8) = 0.1;  // reference 3 x 0.1 / 6 = 0.05
  for (double off : {0.0, 1.0}) {
    hc::TriggerDetector checked(first_two(), std::vector<hc::Vec2>{{0, 0}, {1, 0}, {2, 0}}, c, 10.0);
    checked.set_spatial_check({q0, q1}, 2.0);
    EXPECT_NEAR(checked.spatial_reference(), 0.05, 1e-12);
    std::vector<hc::Vec9> s{at(10, 10), q0[0], q0[1], q0[2]};
    for (std::size_t i = 1; i < s.size(); ++i) s[i](8) = off;
    bool fired = false;
    for (std::size_t i = 0; i < s.size(); ++i) fired = checked.push(0.1 * static_cast<double>(i), s[i]).has_value() || fired;
    EXPECT_EQ(fired, off == 0.0) << off;
    EXPECT_EQ(checked.last_gate() == hc::TriggerDetector::Gate::Spatial, off != 0.0) << off;
    if (off != 0.0) { EXPECT_GT(checked.spatial_rejections(), 0u); }  // the clean stream's partial matches may be too
  }
  expect_validation_errors(exact_config(), {
      {&hc::TriggerConfig::spatial_check, -1.0, "trigger.spatial_check must be 0 (off) or in (0, 10]"},
      {&hc::TriggerConfig::spatial_check, 10.5, "trigger.spatial_check must be 0 (off) or in (0, 10]"},
  });
}

TEST(MultiTemplateTest, ScoresAreNormalisedByEachTemplatesThreshold) {
  // Stream (i, 0.3), i = 0..5. Six-frame template (i, 0): every local cost is 0.3, d = 1.8, eps = 3,
  // score 0.6. Three-frame template (3..5, 0.7): local costs >= 0.4, d = 1.2, eps = 1.5, score 0.8.
  // The raw distance prefers the short template, the normalised score the long one.
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 10.0;  // never confirm: look at the score only
  const std::vector<hc::Vec2> s6{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}}, s3{{3, 0.7}, {4, 0.7}, {5, 0.7}};
  hc::TriggerDetector det(first_two(), std::vector<std::vector<hc::Vec2>>{s3, s6}, c, 10.0);
  for (int i = 0; i < 6; ++i) det.push(0.1 * i, at(i, 0.3));
  EXPECT_NEAR(det.last_score(), 0.6, 1e-12);
  EXPECT_NEAR(det.last_distance(), 1.8, 1e-12);
  EXPECT_EQ(det.best_template(), 1u);
  EXPECT_NEAR(det.threshold(), 1.5, 1e-12);  // eps of the first template
}

namespace {
// A straight group (0.05 i, 0), i < n, for the progress tests.
std::vector<hc::Vec2> progress_ramp(std::size_t n) {
  std::vector<hc::Vec2> ramp;
  for (std::size_t i = 0; i < n; ++i) ramp.emplace_back(0.05 * static_cast<double>(i), 0.0);
  return ramp;
}
hc::ProgressConfig smoothing_config(double t) {
  hc::ProgressConfig c;
  c.smoothing = t;
  return c;
}
}  // namespace

TEST(ProgressSmoothingTest, ExactTempoIsTrackedExactlyAndAPauseSlowsTheOutput) {
  const std::size_t n = 60;
  const auto ramp = progress_ramp(n);
  const hc::ProgressConfig raw, smooth = smoothing_config(0.3);
  hc::ProgressEstimator er(first_two(), ramp, raw), es(first_two(), ramp, smooth);
  for (std::size_t i = 0; i < n / 2; ++i) {  // authored tempo: the DTW argmin is i + 1, the tracker stays on it
    EXPECT_NEAR(es.push(at(ramp[i].x(), 0)), static_cast<double>(i + 1) / n, 1e-12);
    er.push(at(ramp[i].x(), 0));
  }
  const double mid = es.progress();
  std::vector<double> during;
  for (std::size_t i = 0; i < n; ++i) {  // pause at the middle pose for one group length
    er.push(at(ramp[n / 2 - 1].x(), 0));
    during.push_back(es.push(at(ramp[n / 2 - 1].x(), 0)));
  }
  EXPECT_NEAR(er.progress(), 0.5, 1e-12);  // unsmoothed: stays at the pose
  const double first_half = during[n / 2 - 1] - mid, second_half = during.back() - during[n / 2 - 1];
  EXPECT_GT(first_half, 0.0);               // the tracker coasts at the authored tempo for a while...
  EXPECT_LT(during.back(), 0.75);           // ...less far than a clock (which would reach 1.0)
  EXPECT_LT(second_half, first_half);       // and decelerates
}

TEST(ProgressSmoothingTest, TrackerStartedAtTheUsersTempoFollowsATwiceFasterUser) {
  // The user moves at 2x the authored tempo (frame k at ramp[2k + 1]); the raw DTW argmin is then
  // 2k + 2 (checked below), i.e. progress 2 (k + 1) / n. A tracker started at tempo 2 predicts
  // exactly that, so its innovation stays 0 and it equals the truth; started at the authored
  // tempo it lags behind.
  const std::size_t n = 60;
  const auto ramp = progress_ramp(n);
  const hc::ProgressConfig raw, smooth = smoothing_config(0.3);
  hc::ProgressEstimator er(first_two(), ramp, raw), fast(first_two(), ramp, smooth), slow(first_two(), ramp, smooth);
  fast.reset(2.0);
  slow.reset(0.0);  // not positive: the authored tempo
  double lag = 0.0;
  for (std::size_t k = 0; k < n / 2; ++k) {
    const auto v = at(ramp[2 * k + 1].x(), 0);
    const double truth = 2.0 * static_cast<double>(k + 1) / n;
    ASSERT_NEAR(er.push(v), truth, 1e-12) << k;
    EXPECT_NEAR(fast.push(v), truth, 1e-12) << k;
    lag += truth - slow.push(v);
  }
  EXPECT_GT(lag / static_cast<double>(n / 2), 0.05);  // the authored-tempo start lags by > 5 % on average
}

TEST(SlopeConstraintTest, TwiceFasterFiresFiveTimesFasterDoesNot) {
  // Template (i, 0), i = 0..9, 10 Hz: 1 s. Stream: far (-20, 0) frames, the gesture, far (30, 30).
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  const auto fires = [&](const hc::TriggerConfig& c, const std::vector<double>& gesture) {
    hc::TriggerDetector det(first_two(), y, c, 10.0);
    std::vector<double> xs{-20, -20};
    xs.insert(xs.end(), gesture.begin(), gesture.end());
    std::optional<hc::Detection> first;
    for (std::size_t i = 0; i < xs.size() + 2; ++i) {
      auto d = det.push(0.1 * static_cast<double>(i), i < xs.size() ? at(xs[i], 0) : at(30, 30));
      if (d && !first) first = d;
    }
    return first;
  };
  const std::vector<double> twice{0.5, 2.5, 4.5, 6.5, 8.5}, five{2, 7};
  hc::TriggerConfig c = exact_config();
  c.max_speedup = 3;
  // 2x: each frame covers two samples at cost 0.5, d = 10 x 0.5 = 5 < eps = 0.6 x 10; after frame 6.5
  // the best d is 8 (9 matched to 6.5 costs 2.5), so it fires at 8.5 (t = 0.6 s), start 0.5 at t = 0.2 s.
  c.a = 0.6;
  auto d2 = fires(c, twice);
  ASSERT_TRUE(d2.has_value());
  EXPECT_DOUBLE_EQ(d2->distance, 5.0);
  EXPECT_NEAR(d2->match_end, 0.6, 1e-12);
  EXPECT_NEAR(d2->match_start, 0.2, 1e-12);
  // The duration gate at 0.6 x template would reject it: 0.5 s matched against 1 s.
  hc::TriggerConfig gated = exact_config();
  gated.a = 0.6;
  gated.min_duration_ratio = 0.6;
  EXPECT_FALSE(fires(gated, twice).has_value());
  // 5x: two frames, d = 12 unconstrained, below eps = 1.5 x 10 = 15: fires without the constraint,
  // not with max_speedup 3 (two frames cover at most 6 samples; including a far frame costs > 20).
  c.a = 1.5;
  hc::TriggerConfig free = c;
  free.max_speedup = 0;
  auto d5 = fires(free, five);
  ASSERT_TRUE(d5.has_value());
  EXPECT_DOUBLE_EQ(d5->distance, 12.0);
  EXPECT_FALSE(fires(c, five).has_value());
  hc::TriggerConfig bad = c;
  bad.max_speedup = 11;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  EXPECT_TRUE(static_cast<bool>(hc::validate(c)));
}

TEST(VelocityFeatureTest, CurveVelocityIsTheHandComputedDifference) {
  const std::vector<hc::Vec2> c{{0, 0}, {1, 0}, {3, 1}, {6, 3}};
  const auto v1 = hc::curve_velocity(c, 10.0, 1);  // (y_i - y_{i-1}) x 10 Hz, v_0 = v_1
  ASSERT_EQ(v1.size(), 4u);
  EXPECT_TRUE(v1[0].isApprox(hc::Vec2(10, 0)));
  EXPECT_TRUE(v1[1].isApprox(hc::Vec2(10, 0)));
  EXPECT_TRUE(v1[2].isApprox(hc::Vec2(20, 10)));
  EXPECT_TRUE(v1[3].isApprox(hc::Vec2(30, 20)));
  const auto v2 = hc::curve_velocity(c, 10.0, 2);  // (y_i - y_{i-2}) x 10 / 2
  EXPECT_TRUE(v2[2].isApprox(hc::Vec2(15, 5)));
  EXPECT_TRUE(v2[3].isApprox(hc::Vec2(25, 15)));
  EXPECT_TRUE(v2[0].isApprox(hc::Vec2(15, 5)));
  EXPECT_TRUE(v2[1].isApprox(hc::Vec2(15, 5)));
  for (const auto& v : hc::curve_velocity({{1, 1}}, 10.0, 1)) EXPECT_TRUE(v.isZero());
}

TEST(VelocityFeatureTest, SpringAddsTheWeightedVelocityCost) {
  // One-sample template y = (0, 0), dy = (1, 0), w = 2: d = |x| + 2 |dx - (1, 0)| (no warping possible).
  hc::Spring one({{0, 0}});
  one.set_velocity({{1, 0}}, 2.0);
  EXPECT_DOUBLE_EQ(one.push(hc::Vec2(0, 0), hc::Vec2(0, 0)), 2.0);
  EXPECT_DOUBLE_EQ(one.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 5.0);
  // Two samples y = (0,0), (1,0), dy = (10,0) both, w = 0.5; stream (0,0) dx (0,0), then (1,0) dx (10,0).
  // d(1,1) = 0 + 0.5 x 10 = 5; d(2,1) = 1 + 0 (star) = 1; d(2,2) = 0 + min(5, d(1,2) = 1 + 5 + 5, 1) = 1.
  hc::Spring two({{0, 0}, {1, 0}});
  two.set_velocity({{10, 0}, {10, 0}}, 0.5);
  two.push(hc::Vec2(0, 0), hc::Vec2(0, 0));
  EXPECT_DOUBLE_EQ(two.push(hc::Vec2(1, 0), hc::Vec2(10, 0)), 1.0);
  // Without the channel, push(x, dx) is push(x); a size mismatch turns it off.
  hc::Spring plain({{0, 0}, {1, 0}});
  plain.set_velocity({{10, 0}}, 0.5);
  EXPECT_FALSE(plain.has_velocity());
  EXPECT_DOUBLE_EQ(plain.push(hc::Vec2(5, 0), hc::Vec2(99, 0)), 9.0);  // 5 + 4
}

TEST(VelocityFeatureTest, AllSpringVariantsAgreeWithTheVelocityChannel) {
  // Unconstrained, with tail tracking, and slope-constrained with R >= m (no effective limit).
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  std::vector<hc::Vec2> y, yv;
  for (int i = 0; i < 12; ++i) { y.emplace_back(n01(rng), n01(rng)); yv.emplace_back(n01(rng), n01(rng)); }
  hc::Spring a(y), b(y, 0.3), c(y, 0.3, 12);
  for (auto* s : {&a, &b, &c}) s->set_velocity(yv, 0.7);
  for (int t = 0; t < 60; ++t) {
    const hc::Vec2 x(n01(rng), n01(rng)), dx(n01(rng), n01(rng));
    const double da = a.push(x, dx), db = b.push(x, dx), dc = c.push(x, dx);
    EXPECT_NEAR(da, db, 1e-9) << t;
    EXPECT_NEAR(da, dc, 1e-9) << t;
  }
}

TEST(VelocityFeatureTest, DetectorUsesStreamDifferencesAndScalesEps) {
  // Template (i, 0), i = 0..9 at 10 Hz: velocity (10, 0) everywhere, vspread = 10, spread 1, so the
  // velocity weight is w x 1 / 10. Stream at the template's speed (led in by (-2,0), (-1,0)): every
  // position and velocity matches, d = 0. At twice the speed, the positions still match on a path
  // but the velocities (20, 0) cost w / 10 x 10 = w per matched frame.
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 10.0;  // never fire: look at the distance
  c.velocity_weight = 1.0;
  hc::TriggerDetector det(first_two(), y, c, 10.0);
  EXPECT_NEAR(det.threshold(), 2.0 * 0.5 * 10, 1e-12);  // (1 + w) a n
  int k = 0;
  for (int i = -2; i < 10; ++i) det.push(0.1 * k++, at(i, 0));
  EXPECT_NEAR(det.last_distance(), 0.0, 1e-12);
  hc::TriggerDetector fast(first_two(), y, c, 10.0);
  hc::TriggerConfig c0 = c;
  c0.velocity_weight = 0.0;
  hc::TriggerDetector fast0(first_two(), y, c0, 10.0);
  k = 0;
  for (int i = -4; i < 10; i += 2) { fast.push(0.1 * k, at(i, 0)); fast0.push(0.1 * k, at(i, 0)); ++k; }
  // Positions alone: stream 0, 2, 4, 6, 8 against 0..9: samples 1, 3, 5, 7 cost 1 each, 9 costs 1: d = 5.
  EXPECT_NEAR(fast0.last_distance(), 5.0, 1e-12);
  // With velocities: each of the >= 10 cells of a path costs 1 more; the 10-cell path above: 5 + 10.
  EXPECT_NEAR(fast.last_distance(), 15.0, 1e-12);
  hc::TriggerConfig bad = c;
  bad.velocity_weight = 11;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
  bad = c;
  bad.velocity_lag = 0;
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
}

TEST(TimeScaleTest, ResampledCurvesKeepEndsAndInterpolate) {
  const std::vector<hc::Vec2> c{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}};
  const auto half = hc::time_scaled(c, 0.5);  // round(2.5) = 3 samples at index 0, 2, 4
  ASSERT_EQ(half.size(), 3u);
  EXPECT_TRUE(half[1].isApprox(hc::Vec2(2, 0)));
  EXPECT_TRUE(half[2].isApprox(hc::Vec2(4, 0)));
  const auto twice = hc::time_scaled(c, 2.0);  // 10 samples, step 4 / 9
  ASSERT_EQ(twice.size(), 10u);
  EXPECT_TRUE(twice[0].isApprox(hc::Vec2(0, 0)));
  EXPECT_NEAR(twice[1](0), 4.0 / 9.0, 1e-12);
  EXPECT_NEAR(twice[9](0), 4.0, 1e-12);
  EXPECT_EQ(hc::time_scaled(c, 1.0).size(), 5u);
}

TEST(TimeScaleTest, HalfLengthTemplateCatchesATwiceFasterGestureThroughTheDurationGate) {
  // As SlopeConstraintTest: the 2x faster repetition 0.5, 2.5, .., 8.5 is rejected by the 0.6
  // duration gate against the 1 s template. A 0.5x template (0, 2.25, 4.5, 6.75, 9; 0.5 s) matches it
  // diagonally with d = 0.5 + 0.25 + 0 + 0.25 + 0.5 = 1.5 < eps = 0.6 x 5, and 0.5 s >= 0.6 x 0.5 s.
  std::vector<hc::Vec2> y;
  for (int i = 0; i < 10; ++i) y.emplace_back(i, 0);
  hc::TriggerConfig c = exact_config();
  c.a = 0.6;
  c.min_duration_ratio = 0.6;
  c.time_scales = {0.5};
  hc::TriggerDetector det(first_two(), y, c, 10.0);
  EXPECT_EQ(det.template_count(), 2u);
  const std::vector<double> xs{-20, -20, 0.5, 2.5, 4.5, 6.5, 8.5, 30, 30};
  std::optional<hc::Detection> first;
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (auto d = det.push(0.1 * static_cast<double>(i), at(xs[i], xs[i] == 30 ? 30 : 0)); d && !first) first = d;
  ASSERT_TRUE(first.has_value());
  EXPECT_DOUBLE_EQ(first->distance, 1.5);
  EXPECT_NEAR(first->match_end, 0.6, 1e-12);
  EXPECT_EQ(det.best_template(), 1u);
  hc::TriggerConfig bad = c;
  bad.time_scales = {0.1};
  EXPECT_FALSE(static_cast<bool>(hc::validate(bad)));
}

TEST(VelocityFeatureTest, EndGateOnPositionsOnlyLeavesTheVelocityTermOut) {
  // One-sample template, tail = whole template: tail mean cost = the local cost of the last cell.
  // x = (3, 4), y = (0, 0): position cost 5; velocity cost 2 x |(1, 0) - (0, 0)| = 2.
  for (bool positions_only : {false, true}) {
    hc::Spring sp({{0, 0}}, 1.0);
    sp.set_velocity({{0, 0}}, 2.0, positions_only);
    EXPECT_DOUBLE_EQ(sp.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 7.0);
    EXPECT_DOUBLE_EQ(sp.tail_mean_cost(), positions_only ? 5.0 : 7.0);
    hc::Spring sc({{0, 0}}, 1.0, 2);  // slope-constrained variant
    sc.set_velocity({{0, 0}}, 2.0, positions_only);
    EXPECT_DOUBLE_EQ(sc.push(hc::Vec2(3, 4), hc::Vec2(1, 0)), 7.0);
    EXPECT_DOUBLE_EQ(sc.tail_mean_cost(), positions_only ? 5.0 : 7.0);
  }
}

TEST(ConfirmGainTest, SmallImprovementsOnAHeldPoseDoNotPostponeTheFiring) {
  // Template (0,0) (1,0) (2,0) (2,0) (2,0) (2,0): the gesture ends in a held pose. Stream at 10 Hz:
  // far, (0,0), (1,0), then the hold at (2, y) with y = 0.010, 0.009, ..., 0.006, then far. The best
  // path ending at frame 3 puts the four hold samples on (2, 0.010): d = 0.040; then each new hold
  // frame takes over the last samples: d = 0.010 + 3 x 0.009 = 0.037 (frame 4), 0.035 (5), 0.034
  // (6); at frame 7 all five hold frames must be matched: 0.040. Confirmation 0.2 s.
  // Gain 0: every improvement restarts the wait: fires at 0.8 s on the 0.034 minimum (frame 6).
  // Gain 0.1: 0.037 is not below 0.9 x 0.040 = 0.036, 0.035 is (frame 5); 0.034 is not below
  // 0.9 x 0.035: fires at 0.7 s. Gain 0.15: none of them is below 0.034: fires at 0.5 s.
  const std::vector<hc::Vec2> tpl{{0, 0}, {1, 0}, {2, 0}, {2, 0}, {2, 0}, {2, 0}};
  const std::vector<hc::Vec9> s{at(10, 10), at(0, 0), at(1, 0), at(2, 0.010), at(2, 0.009), at(2, 0.008),
                                at(2, 0.007), at(2, 0.006), at(10, 10), at(10, 10)};
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 0.2;
  for (auto [gain, time, match_end, dist] : std::vector<std::tuple<double, double, double, double>>{
           {0.0, 0.8, 0.6, 0.034}, {0.1, 0.7, 0.5, 0.035}, {0.15, 0.5, 0.3, 0.040}}) {
    c.confirm_min_gain = gain;
    ASSERT_TRUE(hc::validate(c));
    hc::TriggerDetector det(first_two(), tpl, c, 10.0);
    std::vector<hc::Detection> fired;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (auto d = det.push(0.1 * static_cast<double>(i), s[i])) fired.push_back(*d);
    ASSERT_EQ(fired.size(), 1u) << "gain " << gain;
    EXPECT_NEAR(fired[0].time, time, 1e-9) << "gain " << gain;
    EXPECT_NEAR(fired[0].match_end, match_end, 1e-9) << "gain " << gain;
    EXPECT_NEAR(fired[0].distance, dist, 1e-12) << "gain " << gain;
  }
  expect_validation_errors(exact_config(), {
      {&hc::TriggerConfig::confirm_min_gain, 0.6, "trigger.confirm_min_gain must be in [0, 0.5]"},
      {&hc::TriggerConfig::confirm_min_gain, -0.01, "trigger.confirm_min_gain must be in [0, 0.5]"},
  });
}

TEST(ConfirmScoreTest, AConfidentCandidateWaitsLess) {
  // Template (0,0) (1,0) (2,0), eps = 1.5. Stream at 10 Hz: far, (0,0), (1,0), (2,y), far...: the
  // match ends at 0.3 s with d = y (at 0.2 s, d = 1). Confirmation 0.4 s. Off: fires at 0.7 s.
  // Reference R = 0.5: y = 0.3 (score 0.2) waits 0.4 x 0.2 / 0.5 = 0.16 s, the first frame after is
  // 0.5 s; y = 0.9 (score 0.6 >= R) waits the full 0.4 s.
  const std::vector<hc::Vec2> tpl{{0, 0}, {1, 0}, {2, 0}};
  hc::TriggerConfig c = exact_config();
  c.confirm_s = 0.4;
  for (auto [ref, y, time] : std::vector<std::tuple<double, double, double>>{
           {0.0, 0.3, 0.7}, {0.5, 0.3, 0.5}, {0.5, 0.9, 0.7}}) {
    c.confirm_score_ref = ref;
    ASSERT_TRUE(hc::validate(c));
    hc::TriggerDetector det(first_two(), tpl, c, 10.0);
    std::vector<hc::Vec9> s{at(10, 10), at(0, 0), at(1, 0), at(2, y)};
    s.resize(12, at(10, 10));
    std::vector<hc::Detection> fired;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (auto d = det.push(0.1 * static_cast<double>(i), s[i])) fired.push_back(*d);
    ASSERT_EQ(fired.size(), 1u) << ref << " " << y;
    EXPECT_NEAR(fired[0].time, time, 1e-9) << ref << " " << y;
    EXPECT_NEAR(fired[0].match_end, 0.3, 1e-9);
  }
  expect_validation_errors(exact_config(), {
      {&hc::TriggerConfig::confirm_score_ref, 1.5, "trigger.confirm_score_ref must be 0 (off) or in (0, 1]"},
      {&hc::TriggerConfig::confirm_score_ref, -0.1, "trigger.confirm_score_ref must be 0 (off) or in (0, 1]"},
  });
}

TEST(ProgressResumeTest, ResumingAtAProgressAlignsFromThereAndNeverReportsLess) {
  // Group: x = 0, 1, ..., 9 (samples 1..10). A live frame at x = 6 (sample 7):
  // resumed at 0.5 (alignment from sample 5): d_5 = 2, d_6 = 1, d_7 = 1, d_8 = 2 (normalised by the
  // samples since, 1 / sqrt(i - 5): 2, 1, 0.71, 1.15), so progress 0.7. Fresh: d_i / sqrt(i) is
  // smallest at i = 1 (6 / 1), so progress 0.1.
  std::vector<hc::Vec2> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 0.0);
  hc::ProgressEstimator fresh(first_two(), line, {}), resumed(first_two(), line, {});
  resumed.reset(1.0, 0.5);
  EXPECT_DOUBLE_EQ(resumed.progress(), 0.5);
  EXPECT_DOUBLE_EQ(fresh.push(at(6, 0)), 0.1);
  EXPECT_DOUBLE_EQ(resumed.push(at(6, 0)), 0.7);
  // A pose behind the resume point cannot pull it back: at x = 1 the best resumed cell is sample 5.
  hc::ProgressEstimator behind(first_two(), line, {});
  behind.reset(1.0, 0.5);
  EXPECT_DOUBLE_EQ(behind.push(at(1, 0)), 0.5);
  hc::ProgressConfig free;
  free.monotonic = false;
  hc::ProgressEstimator unclamped(first_two(), line, free);
  unclamped.reset(1.0, 0.5);
  EXPECT_DOUBLE_EQ(unclamped.push(at(1, 0)), 0.5);  // the alignment itself starts at sample 5
  // Out-of-range starts are clamped, not trusted.
  hc::ProgressEstimator odd(first_two(), line, {});
  odd.reset(1.0, 7.0);
  EXPECT_DOUBLE_EQ(odd.progress(), 1.0);
}

namespace {
// Template B of MultiTemplateTest in the plane of first_two(), performed with the head's z (off
// the plane) moving dz per frame: frames far, far, (0, 0, 0), (0, 1, dz), (0, 2, 2 dz), far.
std::vector<std::optional<hc::Detection>> feed_off_plane(hc::TriggerDetector& det, double dz) {
  std::vector<hc::Vec9> s{at(10, 10), at(10, 10), at(0, 0), at(0, 1), at(0, 2), at(10, 10)};
  s[3](2) = dz;
  s[4](2) = 2 * dz;
  std::vector<std::optional<hc::Detection>> out;
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(det.push(0.1 * static_cast<double>(i), s[i]));
  return out;
}
}  // namespace

TEST(OffPlaneGateTest, AMatchWhoseMotionIsMostlyAcrossThePlaneIsRejected) {
  // The match is frames 2..4. Its two steps move 1 in the plane and dz across it: with dz = 2 the
  // out-of-plane share is (4 + 4) / (4 + 4 + 1 + 1) = 0.8 (the jump into frame 2 is not the match's).
  const std::vector<hc::Vec2> b{{0, 0}, {0, 1}, {0, 2}};
  hc::TriggerConfig c = exact_config();
  c.a = 0.3;
  for (double dz : {0.0, 2.0}) {
    hc::TriggerDetector off(first_two(), b, c, 10.0);  // the gate off: the paper fires on the plane's shadow
    const auto d = feed_off_plane(off, dz);
    ASSERT_TRUE(d[4].has_value()) << dz;
    EXPECT_TRUE(std::isnan(d[4]->off_plane));
  }
  c.plane_max_out = 0.9;
  hc::TriggerDetector loose(first_two(), b, c, 10.0);
  auto d = feed_off_plane(loose, 2.0);
  ASSERT_TRUE(d[4].has_value());
  EXPECT_NEAR(d[4]->off_plane, 0.8, 1e-12);
  c.plane_max_out = 0.5;
  hc::TriggerDetector strict(first_two(), b, c, 10.0);
  d = feed_off_plane(strict, 2.0);
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_FALSE(d[i].has_value()) << i;
  hc::TriggerDetector in_plane(first_two(), b, c, 10.0);
  d = feed_off_plane(in_plane, 0.0);
  ASSERT_TRUE(d[4].has_value()) << "the gesture itself, in its plane, still fires";
  EXPECT_NEAR(d[4]->off_plane, 0.0, 1e-12);
  // Rejected by the gate, the match is reported as such (the watch tool's "gate").
  hc::TriggerDetector seen(first_two(), b, c, 10.0);
  (void)feed_off_plane(seen, 0.0);  // arms the stream history; the re-arm keeps the last frame
  std::vector<hc::Vec9> s{at(10, 10), at(0, 0), at(0, 1), at(0, 2)};
  s[2](2) = 2.0;
  s[3](2) = 4.0;
  for (std::size_t i = 0; i < s.size(); ++i) (void)seen.push(1.0 + 0.1 * static_cast<double>(i), s[i]);
  EXPECT_EQ(seen.last_gate(), hc::TriggerDetector::Gate::OffPlane);
  expect_validation_errors(exact_config(), {
      {&hc::TriggerConfig::plane_max_out, -0.1, "trigger.plane_max_out must be 0 (off) or in (0, 1]"},
      {&hc::TriggerConfig::plane_max_out, 1.5, "trigger.plane_max_out must be 0 (off) or in (0, 1]"},
  });
}
