// Per-frame update cost of trigger detection: streaming SPRING (ours) vs the paper's naive
// recompute (full DTW of the last n frames at every frame), with 1 and 20 active groups, n = 600.
// Prints JSON. Usage: bench_collab_update [--n 600] [--frames 3000] [--naive-frames 60]
//   [--max-speedup R] [--velocity W] [--relative RHO] [--templates K]
// --templates K: each streaming group has K templates of n samples (a trigger group with K - 1
// examples); the naive baseline stays the paper's single template.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "core/progress_estimator.hpp"
#include "core/score_baseline.hpp"
#include "core/trigger_detector.hpp"

namespace hc = hrc::collaboration;

namespace {

std::vector<hc::Vec9> random_walk(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> step(0.0, 0.01);
  std::vector<hc::Vec9> out(n);
  hc::Vec9 v = hc::Vec9::Zero();
  for (auto& f : out) {
    for (int k = 0; k < 9; ++k) v(k) += step(rng);
    f = v;
  }
  return out;
}

// Trigger parameters of the streaming detector (--velocity W, --max-speedup R; default: the model's).
hc::TriggerConfig g_cfg;
std::size_t g_templates = 1;  // streaming detector only (--templates K)

template <class Detector>
Detector make_detector(const hc::PcaProjection& p, const std::vector<hc::Vec2>& curve, const hc::TriggerConfig& cfg,
                       std::size_t g, std::size_t n) {
  if constexpr (std::is_same_v<Detector, hc::TriggerDetector>) {
    std::vector<std::vector<hc::Vec2>> curves{curve};
    for (std::size_t k = 1; k < g_templates; ++k) {  // further performances, projected with the same PCA
      std::vector<hc::Vec2> c;
      for (const auto& v : random_walk(n, 1000 * (k + 1) + g)) c.push_back(p.project(v));
      curves.push_back(std::move(c));
    }
    return Detector(p, std::move(curves), cfg, 90.0);
  } else {
    return Detector(p, curve, cfg, 90.0);
  }
}

template <class Detector>
double us_per_frame_per_group(std::size_t groups, std::size_t n, std::size_t warm, std::size_t frames,
                              const std::vector<hc::Vec9>& stream, std::size_t& fired) {
  std::vector<Detector> dets;
  for (std::size_t g = 0; g < groups; ++g) {
    auto templ = random_walk(n, 100 + g);
    Eigen::Matrix<double, 9, Eigen::Dynamic> m(9, static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) m.col(static_cast<Eigen::Index>(i)) = templ[i];
    auto pg = hc::pca_project(m);
    hc::TriggerConfig cfg = g_cfg;
    cfg.a = 1e-6;  // never fire: measure the steady-state update
    dets.push_back(make_detector<Detector>(pg.projection, pg.curve, cfg, g, n));
  }
  std::size_t k = 0;
  for (; k < warm; ++k)
    for (auto& d : dets) fired += d.push(static_cast<double>(k) / 90.0, stream[k % stream.size()]).has_value();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t e = k + frames; k < e; ++k)
    for (auto& d : dets) fired += d.push(static_cast<double>(k) / 90.0, stream[k % stream.size()]).has_value();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return 1e6 * s / static_cast<double>(frames * groups);
}

double progress_us(std::size_t n, std::size_t frames, const std::vector<hc::Vec9>& stream) {
  auto templ = random_walk(n, 7);
  Eigen::Matrix<double, 9, Eigen::Dynamic> m(9, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) m.col(static_cast<Eigen::Index>(i)) = templ[i];
  auto pg = hc::pca_project(m);
  hc::ProgressEstimator est(pg.projection, pg.curve, {});
  double sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < frames; ++k) sink += est.push(stream[k % stream.size()]);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink < 0) std::puts("");
  return 1e6 * s / static_cast<double>(frames);
}

// Worst-case add-on of relative acceptance: one quantile query of a full 4 s window at 90 Hz (the
// detector queries only when a score is below relative_max_score, never in the runs above).
double quantile_us() {
  hc::ScoreBaseline b(360);
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> score(1.0, 0.7);
  for (int i = 0; i < 360; ++i) b.push(score(rng));
  const int reps = 200000;
  double sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) { b.push(score(rng)); sink += b.quantile(0.5); }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink < 0) std::puts("");
  return 1e6 * s / reps;
}

std::size_t arg(int argc, char** argv, const char* name, std::size_t def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], name)) return static_cast<std::size_t>(std::strtoul(argv[i + 1], nullptr, 10));
  return def;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = arg(argc, argv, "--n", 600);
  const std::size_t frames = arg(argc, argv, "--frames", 3000);
  const std::size_t naive_frames = arg(argc, argv, "--naive-frames", 60);
  g_cfg.max_speedup = static_cast<int>(arg(argc, argv, "--max-speedup", 0));
  g_templates = std::max<std::size_t>(1, arg(argc, argv, "--templates", 1));
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--velocity")) g_cfg.velocity_weight = std::strtod(argv[i + 1], nullptr);
    else if (!std::strcmp(argv[i], "--relative")) g_cfg.relative_ratio = std::strtod(argv[i + 1], nullptr);
  const auto stream = random_walk(5000, 1);
  std::size_t fired = 0;
  std::string rows;
  for (std::size_t groups : {std::size_t{1}, std::size_t{20}}) {
    const double s = us_per_frame_per_group<hc::TriggerDetector>(groups, n, n, frames, stream, fired);
    const double nv = us_per_frame_per_group<hc::NaiveTriggerDetector>(groups, n, n, naive_frames, stream, fired);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s    {\"active_groups\": %zu, \"n\": %zu, \"streaming_us_per_frame_per_group\": %.3f, "
                  "\"naive_us_per_frame_per_group\": %.1f, \"speedup\": %.1f, \"streaming_us_per_frame\": %.2f}",
                  rows.empty() ? "" : ",\n", groups, n, s, nv, nv / s, s * static_cast<double>(groups));
    rows += buf;
  }
  std::printf("{\n  \"benchmark\": \"bench_collab_update\",\n  \"detector\": \"SPRING with end gate (tail 0.2) vs full DTW of last n frames\",\n"
              "  \"max_speedup\": %d, \"velocity_weight\": %g, \"relative_ratio\": %g, \"templates\": %zu,\n"
              "  \"frames_streaming\": %zu, \"frames_naive\": %zu,\n  \"results\": [\n%s\n  ],\n"
              "  \"progress_estimator_us_per_frame\": %.3f,\n  \"relative_push_and_quantile_us\": %.3f,\n  \"fired\": %zu\n}\n",
              g_cfg.max_speedup, g_cfg.velocity_weight, g_cfg.relative_ratio, g_templates, frames, naive_frames, rows.c_str(),
              progress_us(n, frames, stream), quantile_us(), fired);
  return 0;
}
