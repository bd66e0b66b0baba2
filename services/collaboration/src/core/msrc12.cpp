#include "core/msrc12.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace hrc::collaboration {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

Result<MotionClip> load_sequence(const std::filesystem::path& file, double& t0_us) {
  std::ifstream in(file);
  if (!in) return make_error(ErrorCode::Io, file.string() + ": cannot open");
  std::string line;
  std::getline(in, line);
  MotionClip clip;
  clip.rate_hz = 30.0;
  bool first = true;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    const auto c = split(line);
    if (c.size() != 10) return make_error(ErrorCode::Parse, file.string() + ":" + std::to_string(lineno) + ": expected 10 fields");
    const double ts = std::stod(c[0]);
    if (first) { t0_us = ts; first = false; }
    MotionFrame f;
    f.t = (ts - t0_us) * 1e-6;
    for (int k = 0; k < 9; ++k) f.v(k) = std::stod(c[static_cast<std::size_t>(k + 1)]);
    if (f.v.isZero()) continue;  // not tracked
    if (!clip.frames.empty() && !(f.t > clip.frames.back().t)) continue;
    clip.frames.push_back(f);
  }
  return clip;
}

}  // namespace

Result<std::vector<Msrc12Sequence>> load_msrc12(const std::filesystem::path& dir,
                                                const std::function<void(std::size_t, std::size_t)>& progress) {
  std::ifstream meta(dir / "sequences.csv");
  if (!meta) return make_error(ErrorCode::Io, (dir / "sequences.csv").string() + ": cannot open");
  std::map<std::string, std::vector<double>> aps_us;
  {
    std::ifstream ap(dir / "action_points.csv");
    if (!ap) return make_error(ErrorCode::Io, (dir / "action_points.csv").string() + ": cannot open");
    std::string line;
    std::getline(ap, line);
    while (std::getline(ap, line)) {
      const auto c = split(line);
      if (c.size() < 9) continue;
      aps_us[c[0]].push_back(std::stod(c[7]));
    }
  }
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(meta, line);
  while (std::getline(meta, line)) {
    auto c = split(line);
    if (c.size() >= 9) rows.push_back(std::move(c));
  }
  std::vector<Msrc12Sequence> out;
  try {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (progress) progress(i, rows.size());
      const auto& c = rows[i];
      const auto file = dir / "sequences" / (c[0] + ".csv");
      if (!std::filesystem::exists(file)) continue;
      double t0 = 0.0;
      auto clip = load_sequence(file, t0);
      if (!clip) return clip.error();
      Msrc12Sequence s{c[0], std::stoi(c[3]), c[5], std::move(*clip), {}};
      for (double us : aps_us[c[0]]) s.action_points.push_back((us - t0) * 1e-6);
      std::sort(s.action_points.begin(), s.action_points.end());
      out.push_back(std::move(s));
    }
  } catch (const std::exception& e) {  // std::stod on a malformed cell
    return make_error(ErrorCode::Parse, std::string("msrc12: malformed number: ") + e.what());
  }
  return out;
}

namespace {

void match_detections(const std::vector<double>& det, const std::vector<double>& aps, double window,
                      Msrc12PairResult& r) {
  struct Cand { double err; std::size_t d, a; };
  std::vector<Cand> c;
  for (std::size_t i = 0; i < det.size(); ++i)
    for (std::size_t j = 0; j < aps.size(); ++j)
      if (std::abs(det[i] - aps[j]) <= window) c.push_back({std::abs(det[i] - aps[j]), i, j});
  std::sort(c.begin(), c.end(), [](const Cand& x, const Cand& y) { return x.err < y.err; });
  std::vector<bool> used_d(det.size()), used_a(aps.size());
  for (const auto& x : c) {
    if (used_d[x.d] || used_a[x.a]) continue;
    used_d[x.d] = used_a[x.a] = true;
    r.errors_s.push_back(x.err);
  }
  r.matched = r.errors_s.size();
  r.false_detections = det.size() - r.matched;
}

}  // namespace

MotionClip body_centred(const MotionClip& clip, double tau_s) {
  MotionClip out = clip;
  if (clip.empty()) return out;
  Eigen::Vector3d ema = clip.frames.front().v.head<3>();
  for (std::size_t i = 0; i < clip.size(); ++i) {
    const Eigen::Vector3d head = clip.frames[i].v.head<3>();
    const double dt = i == 0 ? 0.0 : clip.frames[i].t - clip.frames[i - 1].t;
    const double w = 1.0 - std::exp(-dt / tau_s);
    ema += w * (head - ema);
    auto& v = out.frames[i].v;
    v.segment<3>(3) -= head;
    v.segment<3>(6) -= head;
    v.head<3>() = head - ema;
  }
  return out;
}

Result<Msrc12PairResult> evaluate_msrc12_pair(const Msrc12Sequence& author_in, const Msrc12Sequence& act_in,
                                              const Msrc12Protocol& pr) {
  Msrc12Sequence centred_a, centred_b;
  if (pr.centre_tau_s > 0.0) {
    centred_a = author_in;
    centred_a.clip = body_centred(author_in.clip, pr.centre_tau_s);
    centred_b = act_in;
    centred_b.clip = body_centred(act_in.clip, pr.centre_tau_s);
  }
  const auto& author = pr.centre_tau_s > 0.0 ? centred_a : author_in;
  const auto& act = pr.centre_tau_s > 0.0 ? centred_b : act_in;
  const auto& ap = author.action_points;
  const std::size_t k = pr.author_rep;
  if (k < 1 || k + 1 >= ap.size()) return make_error(ErrorCode::OutOfRange, author.id + ": too few action points");
  const auto& clip = author.clip;
  const double t_end = ap[k];
  const double t_start = t_end - pr.template_fraction * (ap[k] - ap[k - 1]);
  const std::size_t b = clip.index_at(t_start), e = clip.index_at(t_end) + 1;
  auto trig = pca_project(clip, b, e);
  if (!trig || e - b < 4) return make_error(ErrorCode::OutOfRange, author.id + ": template too short");
  TriggerDetector det(trig->projection, trig->curve, pr.trigger, clip.rate_hz);

  Msrc12PairResult r{author.id, act.id, author.gesture, author.person, act.action_points.size(), 0, 0, {}, {}, act.clip.size(), 0.0};
  std::vector<double> fired;
  const auto c0 = std::chrono::steady_clock::now();
  for (const auto& f : act.clip.frames)
    if (auto d = det.push(f.t, f.v)) fired.push_back(d->time);
  r.update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  match_detections(fired, act.action_points, pr.window_s, r);

  // Progress over action-point cycles.
  auto cyc = pca_project(clip, clip.index_at(ap[k]), clip.index_at(ap[k + 1]) + 1);
  if (!cyc) return cyc.error();
  ProgressEstimator est(cyc->projection, cyc->curve, pr.progress);
  const double typical = ap[k + 1] - ap[k];
  const auto& aps = act.action_points;
  for (std::size_t j = 0; j + 1 < aps.size(); ++j) {
    const double s = aps[j], en = aps[j + 1];
    if (en - s > 2.0 * typical || en - s < 0.5 * typical) continue;  // long pause or missed annotation
    est.reset();
    std::vector<std::pair<double, double>> tp;
    for (std::size_t i = act.clip.index_at(s); i < act.clip.size() && act.clip.frames[i].t <= en; ++i)
      tp.emplace_back(act.clip.frames[i].t, est.push(act.clip.frames[i].v));
    if (tp.empty()) continue;
    for (int q = 1; q <= 100; ++q) {
      const double t = s + (en - s) * q / 100.0;
      auto it = std::upper_bound(tp.begin(), tp.end(), t, [](double x, auto& p) { return x < p.first; });
      const double estp = it == tp.begin() ? 0.0 : std::prev(it)->second;
      r.progress_errors.push_back(std::abs(estp - q / 100.0));
    }
  }
  return r;
}

}  // namespace hrc::collaboration
