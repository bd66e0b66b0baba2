// Shared fixtures of the trigger-detector tests (test_collab_detection, _acceptance, _rearm).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/authored_task.hpp"
#include "core/eval_metrics.hpp"
#include "core/take_generator.hpp"

namespace hrc::collaboration::trigger_fixtures {

namespace hc = hrc::collaboration;

struct Figures {
  double detected_pct, within_pct, mean_ms, progress_pct;
};

inline Figures run(const hc::GeneratorConfig& g, const hc::ModelConfig& cfg, double act_rate_hz = 0.0) {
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

/// One out-of-range value of a TriggerConfig field and the validation message it must give.
struct BadField {
  double hc::TriggerConfig::*field;
  double value;
  const char* message;
};

/// Sets each case's field on a copy of `base` (which must validate) and expects validate() to fail
/// with exactly the case's message.
inline void expect_validation_errors(const hc::TriggerConfig& base, std::initializer_list<BadField> cases) {
  EXPECT_TRUE(static_cast<bool>(hc::validate(base)));
  for (const auto& k : cases) {
    hc::TriggerConfig c = base;
    c.*k.field = k.value;
    const auto st = hc::validate(c);
    EXPECT_EQ(st ? std::string() : st.error().message, k.message) << k.value;
  }
}

// Projection that keeps the first two coordinates (head x, y): project(v) = (v0, v1).
inline hc::PcaProjection first_two() {
  hc::PcaProjection p;
  p.p(0, 0) = p.p(1, 1) = 1.0;
  p.spread = 1.0;
  return p;
}
inline hc::Vec9 at(double x, double y) {
  hc::Vec9 v = hc::Vec9::Zero();
  v(0) = x;
  v(1) = y;
  return v;
}
inline hc::TriggerConfig exact_config() {
  hc::TriggerConfig c;
  c.threshold = hc::ThresholdMode::Absolute;
  c.a = 0.5;  // eps = 1.5 for 3-frame templates
  c.confirm_s = 0.0;
  c.tail_fraction = 0.0;
  c.min_duration_ratio = 0.0;
  return c;
}

// Semicircle of radius r through n samples: (r cos(pi s), r sin(pi s)), s = 0..1.
inline std::vector<hc::Vec2> semicircle(double r, int n) {
  std::vector<hc::Vec2> c;
  for (int i = 0; i < n; ++i) {
    const double s = 3.14159265358979 * i / (n - 1);
    c.emplace_back(r * std::cos(s), r * std::sin(s));
  }
  return c;
}
// Right hand on a semicircle of radius 0.3 m from (-0.3, 0) to (0.3, 0) over 60 frames at 90 Hz,
// through (0, 0.3) (sign 1) or (0, -0.3) (sign -1), with `still` frames at rest before and after.
inline std::vector<hc::Vec9> semicircle_frames(double sign, int still) {
  std::vector<hc::Vec9> out;
  for (int i = -still; i < 60 + still; ++i) {
    const double u = std::clamp(i / 59.0, 0.0, 1.0);
    hc::Vec9 v = hc::Vec9::Zero();
    v(6) = -0.3 * std::cos(M_PI * u);
    v(7) = sign * 0.3 * std::sin(M_PI * u);
    out.push_back(v);
  }
  return out;
}
// A one-robot ("arm") task authored from the upper semicircle (frames 20..79 of the clip) as Trigger
// group "arc": full sequence Empty [0, 20), "arc" [20, 80), Empty [80, 100).
inline hc::AuthoredTask semicircle_arc_task(const std::string& name) {
  hc::AuthoredTask task;
  task.name = name;
  task.clip.rate_hz = 90.0;
  const auto up = semicircle_frames(1.0, 20);
  for (std::size_t i = 0; i < up.size(); ++i) task.clip.frames.push_back({static_cast<double>(i) / 90.0, up[i]});
  task.robots.emplace_back("arm");
  EXPECT_TRUE(task.robots[0].add_group({"arc", hc::GroupType::Trigger, 20, 80}, task.clip.size()));
  return task;
}
inline hc::TriggerConfig drift_config() {
  hc::TriggerConfig c = exact_config();
  c.a = 0.25;  // eps = 0.25 x 20 = 5 for the 20-sample semicircle; a repetition at radius r costs >= 20 |r - 1|
  c.confirm_s = 0.2;
  return c;
}

}  // namespace hrc::collaboration::trigger_fixtures
