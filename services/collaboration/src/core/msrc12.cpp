#include "core/msrc12.hpp"
#include "core/msrc12_library.hpp"
#include "core/performance_locator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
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

void match_msrc12_detections(const std::vector<double>& det, const std::vector<double>& aps, double window,
                             Msrc12PairResult& r) {
  r.errors_s.clear();  // every field written below starts over: r may hold an earlier matching
  r.missed_aps.clear();
  r.missed_nearest_firing_s.clear();
  r.false_firings.clear();
  r.false_nearest_ap_s.clear();
  r.interval_detected = 0;
  r.interval_errors_s.clear();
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
  const auto nearest = [](double t, const std::vector<double>& xs) {
    double best = std::numeric_limits<double>::quiet_NaN();
    for (double x : xs)
      if (std::isnan(best) || std::abs(x - t) < std::abs(best)) best = x - t;
    return best;
  };
  for (std::size_t j = 0; j < aps.size(); ++j)
    if (!used_a[j]) { r.missed_aps.push_back(aps[j]); r.missed_nearest_firing_s.push_back(nearest(aps[j], det)); }
  for (std::size_t i = 0; i < det.size(); ++i)
    if (!used_d[i]) { r.false_firings.push_back(det[i]); r.false_nearest_ap_s.push_back(nearest(det[i], aps)); }
  // The paper's counting: the first firing in each AP's interval (det is in time order).
  for (std::size_t j = 0; j < aps.size(); ++j) {
    const double before = j > 0 ? aps[j] - aps[j - 1] : (aps.size() > 1 ? aps[1] - aps[0] : window);
    const double after = j + 1 < aps.size() ? aps[j + 1] - aps[j] : before;
    const double lo = aps[j] - 0.5 * before, hi = aps[j] + 0.5 * after;
    const auto it = std::find_if(det.begin(), det.end(), [&](double t) { return t > lo && t <= hi; });
    if (it == det.end()) continue;
    ++r.interval_detected;
    r.interval_errors_s.push_back(std::abs(*it - aps[j]));
  }
}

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

MotionClip highpassed(const MotionClip& clip, double tau_s) {
  MotionClip out = clip;
  if (clip.empty()) return out;
  Vec9 ema = clip.frames.front().v;
  for (std::size_t i = 0; i < clip.size(); ++i) {
    const double dt = i == 0 ? 0.0 : clip.frames[i].t - clip.frames[i - 1].t;
    ema += (1.0 - std::exp(-dt / tau_s)) * (clip.frames[i].v - ema);
    out.frames[i].v = clip.frames[i].v - ema;
  }
  return out;
}

Result<MotionClip> normalised(const MotionClip& clip, double tau_s, double floor_m, bool centre, double reference_m) {
  if (!(tau_s > 0.0)) return make_error(ErrorCode::InvalidArgument, "normalise: tau_s must be > 0");
  if (!(floor_m > 0.0)) return make_error(ErrorCode::InvalidArgument, "normalise: floor_m must be > 0");
  if (!(reference_m > 0.0)) return make_error(ErrorCode::InvalidArgument, "normalise: reference_m must be > 0");
  MotionClip out = highpassed(clip, tau_s);  // deviation from the causal moving mean
  double msd = reference_m * reference_m;     // moving mean squared deviation per coordinate
  for (std::size_t i = 0; i < clip.size(); ++i) {
    const double dt = i == 0 ? 0.0 : clip.frames[i].t - clip.frames[i - 1].t;
    const Vec9 dev = out.frames[i].v;
    msd += (1.0 - std::exp(-dt / tau_s)) * (dev.squaredNorm() / 9.0 - msd);
    const double gain = reference_m / std::max(std::sqrt(msd), floor_m);
    out.frames[i].v = gain * dev;
    if (!centre) out.frames[i].v += clip.frames[i].v - dev;  // the moving mean back
  }
  return out;
}

Result<MotionClip> msrc12_trigger_features(const MotionClip& in, const Msrc12Protocol& pr) {
  const MotionClip mapped = pr.trigger_map ? pr.trigger_map->apply(in) : MotionClip{};
  const MotionClip& c = pr.trigger_map ? mapped : in;
  MotionClip out = pr.trigger_highpass_tau_s > 0.0 ? highpassed(c, pr.trigger_highpass_tau_s) : c;
  if (!(pr.trigger_normalise_tau_s > 0.0)) return out;
  return normalised(out, pr.trigger_normalise_tau_s, pr.trigger_normalise_floor_m, pr.trigger_normalise_centre,
                    pr.trigger_normalise_reference_m);
}

namespace {
/// The first frame of the motion part of [b, e). Walking back from the end: past a pose held at the end, past
/// the motion, to the last still stretch before it (template_still_keep_s of frames within
/// template_still_share x the range's extent of one another), where the motion part starts. A
/// false start followed by a rest is not part of it. No still stretch: b.
std::size_t motion_onset(const MotionClip& clip, std::size_t b, std::size_t e, const Msrc12Protocol& pr) {
  const auto w = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(pr.template_still_keep_s * clip.rate_hz)));
  if (e <= b + w + 1) return b;
  const Vec9 last = clip.frames[e - 1].v;
  double extent = 0.0;
  for (std::size_t i = b; i < e; ++i) extent = std::max(extent, (clip.frames[i].v - last).norm());
  const double radius = pr.template_still_share * extent;
  auto still_until = [&](std::size_t i) {  // frames [i - w, i] within radius of frame i
    for (std::size_t j = i - w; j < i; ++j)
      if ((clip.frames[j].v - clip.frames[i].v).norm() > radius) return false;
    return true;
  };
  std::size_t i = e - 1;
  while (i >= b + w && still_until(i)) --i;   // the pose held at the end
  while (i >= b + w && !still_until(i)) --i;  // the motion
  return i >= b + w ? i - w : b;
}
}  // namespace

std::vector<Msrc12TemplateRange> msrc12_template_ranges(const MotionClip& clip, const std::vector<double>& ap,
                                                        const Msrc12Protocol& pr) {
  std::vector<Msrc12TemplateRange> ranges;
  const std::size_t k = pr.author_rep;
  for (std::size_t j = std::max<std::size_t>(k, 1); j < k + std::max<std::size_t>(pr.templates, 1) && j < ap.size(); ++j) {
    const double t_start = ap[j] - pr.template_fraction * (ap[j] - ap[j - 1]);
    const std::size_t b = clip.index_at(t_start), e = clip.index_at(ap[j] - pr.template_lead_s) + 1;
    if (e <= b + 3 || e > clip.size()) continue;
    ranges.push_back({b, e, j, pr.template_still_share > 0.0 ? motion_onset(clip, b, e, pr) : b});
  }
  return ranges;
}

double msrc12_self_score(const MotionClip& clip, const std::vector<Msrc12TemplateRange>& ranges,
                         const PcaProjection& projection, const std::vector<std::vector<Vec2>>& curves,
                         const TriggerConfig& cfg_in) {
  if (ranges.size() < 2 || curves.size() != ranges.size()) return std::numeric_limits<double>::quiet_NaN();
  TriggerConfig cfg = cfg_in;  // the plain rule: no acceptance beyond the threshold
  cfg.expect_max_score = 0.0;
  cfg.relative_ratio = 0.0;
  cfg.adapt_max = 0;
  cfg.verify_max_score = 0.0;
  std::vector<double> s;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    std::vector<std::vector<Vec2>> others;
    for (std::size_t j = 0; j < ranges.size(); ++j)
      if (j != k) others.push_back(curves[j]);
    TriggerDetector det(projection, std::move(others), cfg, clip.rate_hz);
    const std::size_t len = ranges[k].end - ranges[k].begin;
    const std::size_t from = ranges[k].begin - std::min(ranges[k].begin, len / 3);
    const std::size_t to = std::min(clip.size(), ranges[k].end + len / 5);
    double lo = std::numeric_limits<double>::infinity();
    for (std::size_t i = from; i < to; ++i) {
      det.push(clip.frames[i].t, clip.frames[i].v);
      if (i + len / 5 + 1 >= ranges[k].end) lo = std::min(lo, det.last_score());
    }
    s.push_back(lo);
  }
  const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
  std::nth_element(s.begin(), mid, s.end());
  return *mid;
}

std::size_t msrc12_offset_misses(const Msrc12PairResult& r, double window) {
  const std::size_t n = std::min(r.detections.size(), r.detection_scores.size());
  std::vector<bool> unmatched(n, false);
  std::vector<double> matched_scores;
  for (std::size_t i = 0; i < n; ++i) {
    unmatched[i] = std::find(r.false_firings.begin(), r.false_firings.end(), r.detections[i]) != r.false_firings.end();
    if (!unmatched[i]) matched_scores.push_back(r.detection_scores[i]);
  }
  if (matched_scores.size() < 2) return 0;
  const auto mid = matched_scores.begin() + static_cast<std::ptrdiff_t>(matched_scores.size() / 2);
  std::nth_element(matched_scores.begin(), mid, matched_scores.end());
  const double median = *mid;
  std::vector<bool> used(n, false);
  std::size_t count = 0;
  for (double ap : r.missed_aps) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i)
      if (best == n || std::abs(r.detections[i] - ap) < std::abs(r.detections[best] - ap)) best = i;
    if (best == n || used[best] || !unmatched[best] || r.detection_scores[best] > median) continue;
    const double off = std::abs(r.detections[best] - ap);
    if (off <= window || off > 2.0 * window) continue;
    used[best] = true;
    ++count;
  }
  return count;
}

double msrc12_user_tempo(const std::vector<double>& aps, std::size_t j, double authored, double weight,
                         std::size_t cycles) {
  if (!(weight > 0.0) || !(authored > 0.0)) return 1.0;
  double sum = 0.0;  // the user's last acted cycles of plausible length
  std::size_t n = 0;
  for (std::size_t i = std::min(j, aps.empty() ? 0 : aps.size() - 1); i > 0 && n < std::max<std::size_t>(cycles, 1); --i) {
    const double c = aps[i] - aps[i - 1];
    if (c <= 2.0 * authored && c >= 0.5 * authored) { sum += c; ++n; }
  }
  if (n == 0) return 1.0;
  return std::clamp(std::pow(authored * static_cast<double>(n) / sum, weight), 0.5, 2.0);
}

double msrc12_trigger_score(std::size_t action_points, std::size_t matched, std::size_t false_detections,
                            double mean_error_ms) {
  if (action_points == 0) return 0.0;
  const double per100 = 100.0 / static_cast<double>(action_points);
  return per100 * static_cast<double>(matched) - per100 * static_cast<double>(false_detections) - 0.01 * mean_error_ms;
}

std::map<int, double> choose_per_gesture_a(const std::map<double, std::vector<Msrc12PairResult>>& results_by_a) {
  std::map<int, std::pair<double, double>> best;  // gesture -> (score, a)
  for (const auto& [a, rs] : results_by_a) {  // ascending a: a tie keeps the smaller one
    struct Acc { std::size_t aps = 0, matched = 0, fals = 0; double err = 0; };
    std::map<int, Acc> acc;
    for (const auto& r : rs) {
      auto& x = acc[r.gesture];
      x.aps += r.action_points;
      x.matched += r.matched;
      x.fals += r.false_detections;
      for (double e : r.errors_s) x.err += e;
    }
    for (const auto& [g, x] : acc) {
      const double mean_ms = x.matched ? 1000.0 * x.err / static_cast<double>(x.matched) : 0.0;
      const double sc = msrc12_trigger_score(x.aps, x.matched, x.fals, mean_ms);
      auto it = best.find(g);
      if (it == best.end() || sc > it->second.first) best[g] = {sc, a};
    }
  }
  std::map<int, double> out;
  for (const auto& [g, sa] : best) out[g] = sa.second;
  return out;
}

Msrc12PairResult fuse_msrc12_results(const Msrc12PairResult& base, const Msrc12PairResult& extra, double merge_s,
                                     double window_s, bool require_both) {
  std::vector<std::pair<double, double>> fired;  // (time, score)
  const auto near = [merge_s](const std::vector<double>& ts, double t) {
    return std::any_of(ts.begin(), ts.end(), [&](double x) { return std::abs(x - t) <= merge_s; });
  };
  for (std::size_t i = 0; i < base.detections.size(); ++i)
    if (!require_both || near(extra.detections, base.detections[i]))
      fired.emplace_back(base.detections[i], base.detection_scores[i]);
  for (std::size_t i = 0; i < extra.detections.size() && !require_both; ++i) {
    const double t = extra.detections[i];
    if (std::all_of(base.detections.begin(), base.detections.end(), [&](double b) { return std::abs(b - t) > merge_s; }))
      fired.emplace_back(t, extra.detection_scores[i]);
  }
  std::sort(fired.begin(), fired.end());
  Msrc12PairResult r = base;  // the pair and its progress; the matching is redone below
  r.missed_min_score.clear();
  r.missed_gate_tail.clear();
  r.missed_gate_short.clear();
  r.missed_gate_long.clear();
  r.detections.clear();
  r.detection_scores.clear();
  for (const auto& [t, sc] : fired) {
    r.detections.push_back(t);
    r.detection_scores.push_back(sc);
  }
  match_msrc12_detections(r.detections, base.action_point_times, window_s, r);
  for (double m : r.missed_aps) {
    const auto it = std::find(base.missed_aps.begin(), base.missed_aps.end(), m);
    const bool known = it != base.missed_aps.end();
    const auto j = static_cast<std::size_t>(it - base.missed_aps.begin());
    r.missed_min_score.push_back(known ? base.missed_min_score[j] : std::numeric_limits<double>::quiet_NaN());
    r.missed_gate_tail.push_back(known ? base.missed_gate_tail[j] : 0);
    r.missed_gate_short.push_back(known ? base.missed_gate_short[j] : 0);
    r.missed_gate_long.push_back(known ? base.missed_gate_long[j] : 0);
  }
  r.update_seconds = base.update_seconds + extra.update_seconds;
  return r;
}

namespace {

/// evaluate_msrc12_pair; progress = false skips the progress estimate (the fusion's second
/// detector: the fused result keeps the first one's).
/// One detector per other gesture of the author's person, from that person's authored repetitions
/// in one other sequence of it (the first by name; never the author's or the acted sequence).
std::vector<std::unique_ptr<TriggerDetector>> rival_detectors(const Msrc12Library& lib, const Msrc12Sequence& author,
                                                              const Msrc12Sequence& act, const Msrc12Protocol& pr,
                                                              double rate_hz) {
  std::map<int, std::map<std::string, std::vector<const Msrc12LibraryEntry*>>> by;  // gesture -> sequence -> reps
  for (const auto& e : lib.entries)
    if (e.person == author.person && e.gesture != author.gesture && e.sequence != act.id && e.sequence != author.id &&
        e.frames.size() > 1)
      by[e.gesture][e.sequence].push_back(&e);
  std::vector<std::unique_ptr<TriggerDetector>> out;
  for (const auto& [gesture, sequences] : by) {
    std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>> parts;
    for (const auto* e : sequences.begin()->second) {
      Eigen::Matrix<double, 9, Eigen::Dynamic> m(9, static_cast<Eigen::Index>(e->frames.size()));
      for (std::size_t i = 0; i < e->frames.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = e->frames[i];
      parts.push_back(std::move(m));
    }
    auto fit = pca_project_joint(parts, pr.projection_consistency);
    TriggerConfig c = pr.trigger;
    if (auto it = pr.a_per_gesture.find(gesture); it != pr.a_per_gesture.end()) c.a = it->second;
    c.expect_max_score = 0.0;
    out.push_back(std::make_unique<TriggerDetector>(fit.projection, std::move(fit.curves), c, rate_hz));
  }
  return out;
}

Result<Msrc12PairResult> evaluate_pair(const Msrc12Sequence& author_in, const Msrc12Sequence& act_in,
                                       const Msrc12Protocol& pr_in, double expect_anchor, bool progress) {
  if (auto it = pr_in.trigger_map_by_sequence.find(author_in.id); it != pr_in.trigger_map_by_sequence.end()) {
    Msrc12Protocol own = pr_in;
    own.trigger_map = it->second;
    own.trigger_map_by_sequence.clear();
    own.trigger_map_by_person.clear();
    return evaluate_pair(author_in, act_in, own, expect_anchor, progress);
  }
  if (auto it = pr_in.trigger_map_by_person.find(author_in.person); it != pr_in.trigger_map_by_person.end()) {
    Msrc12Protocol own = pr_in;
    own.trigger_map = it->second;
    own.trigger_map_by_person.clear();
    return evaluate_pair(author_in, act_in, own, expect_anchor, progress);
  }
  if (pr_in.trigger_map && pr_in.trigger_fusion) {  // positions and mapped features, either fires
    Msrc12Protocol positions = pr_in, mapped = pr_in;
    positions.trigger_map.reset();
    positions.trigger_fusion = mapped.trigger_fusion = false;
    mapped.library_templates = 0;
    mapped.own_templates = 0;
    mapped.trigger.a *= pr_in.fusion_extra_a_factor;
    for (auto& [g, av] : mapped.a_per_gesture) av *= pr_in.fusion_extra_a_factor;
    auto base = evaluate_pair(author_in, act_in, positions, expect_anchor, progress);
    if (!base) return base;
    auto extra = evaluate_pair(author_in, act_in, mapped, expect_anchor, false);
    if (!extra) return extra;
    return fuse_msrc12_results(*base, *extra, pr_in.fusion_merge_s, pr_in.window_s, pr_in.fusion_require_both);
  }
  Msrc12Protocol pr = pr_in;
  if (auto it = pr.a_per_gesture.find(author_in.gesture); it != pr.a_per_gesture.end()) pr.trigger.a = it->second;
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
  // The trigger detector's features, authored and acted alike (progress uses the body-centred clips).
  const auto author_trigger = msrc12_trigger_features(author.clip, pr);
  if (!author_trigger) return author_trigger.error();
  const auto act_features = msrc12_trigger_features(act.clip, pr);
  if (!act_features) return act_features.error();
  const MotionClip& clip = *author_trigger;
  const MotionClip& act_trigger = *act_features;
  const auto ranges = msrc12_template_ranges(clip, ap, pr);
  if (ranges.empty()) return make_error(ErrorCode::OutOfRange, author.id + ": template too short");
  double period = 0.0;  // mean authored repetition (expected-time acceptance)
  for (const auto& rg : ranges) period += ap[rg.rep] - ap[rg.rep - 1];
  std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>> parts;
  for (const auto& rg : ranges) parts.push_back(to_matrix(clip, rg.begin, rg.end));
  auto fit = pr.plane_prior_weight > 0.0 && pr.library
                 ? pca_project_joint_prior(parts, gesture_prior(*pr.library, author.gesture, author.person),
                                           pr.plane_prior_weight)
                 : pca_project_joint(parts, pr.projection_consistency);
  auto& curves = fit.curves;
  double self_score = std::numeric_limits<double>::quiet_NaN(), self_factor = 1.0;
  if (pr.self_target > 0.0) {  // threshold where a held-out authored repetition scores self_target
    self_score = msrc12_self_score(clip, ranges, fit.projection, curves, pr.trigger);
    if (std::isfinite(self_score)) {
      self_factor = std::clamp(self_score / pr.self_target, 1.0 / pr.self_cap, pr.self_cap);
      pr.trigger.a *= self_factor;
    }
  }
  // The detector of the authored parts (and, teaching from misses, of the taught ones too).
  JointProjection used;  // its projection and own curves
  auto build = [&](JointProjection f, double anchor) {
    std::vector<std::vector<Vec2>> extra;  // gesture library: other persons' nearest repetitions
    if (pr.library && pr.library_templates > 0)
      extra = nearest_library_curves(*pr.library, author.gesture, author.person, f.projection, f.curves,
                                     pr.library_templates);
    std::vector<std::vector<Vec2>> earlier;  // the user's other sessions of the gesture
    if (pr.own_library && pr.own_templates > 0)
      earlier = nearest_own_curves(*pr.own_library, author.gesture, author.person, author.id, act.id, f.projection,
                                   f.curves, pr.own_templates);
    std::vector<std::vector<Vec2>> motions;  // the authored repetitions' motion after their rest
    for (std::size_t r = 0; r < ranges.size() && r < f.curves.size(); ++r)
      if (const std::size_t cut = ranges[r].motion_begin - ranges[r].begin; cut > 0 && cut + 3 < f.curves[r].size())
        motions.emplace_back(f.curves[r].begin() + static_cast<std::ptrdiff_t>(cut), f.curves[r].end());
    used = f;
    std::unique_ptr<TriggerDetector> d;
    if (pr.template_planes && parts.size() >= 2) {  // each repetition in its own plane
      auto first = pca_project(parts.front());
      d = std::make_unique<TriggerDetector>(first.projection, std::move(first.curve), pr.trigger, clip.rate_hz);
      for (std::size_t r = 1; r < parts.size(); ++r) {
        auto own = pca_project(parts[r]);
        d->add_template(std::move(own.projection), std::move(own.curve), 1.0);
      }
      for (auto& c : extra) d->add_template(f.projection, std::move(c), pr.library_eps_factor);
      for (auto& c : earlier) d->add_template(f.projection, std::move(c), pr.own_eps_factor);
    } else {
      d = std::make_unique<TriggerDetector>(f.projection, std::move(f.curves), pr.trigger, clip.rate_hz);
      for (auto& c : extra) d->add_template(std::move(c), pr.library_eps_factor);
      for (auto& c : earlier) d->add_template(std::move(c), pr.own_eps_factor);
    }
    for (auto& c : motions) d->add_template(std::move(c), 1.0);
    if (pr.trigger.expect_max_score > 0.0) d->expect(period / static_cast<double>(ranges.size()), anchor);
    if (pr.trigger.spatial_check > 0.0) d->set_spatial_check(parts, pr.trigger.spatial_check);  // unprojected
    if (pr.trigger.plane_max_out > 0.0) {  // the authored repetitions' own out-of-plane share
      double ref = 0.0;
      for (const auto& part : parts) ref = std::max(ref, off_plane_share(used.projection, part));
      d->set_plane_reference(ref);
    }
    return d;
  };
  auto det = build(std::move(fit), expect_anchor);

  Msrc12PairResult r;
  r.author = author.id;
  r.act = act.id;
  r.gesture = author.gesture;
  r.person = author.person;
  r.action_points = act.action_points.size();
  r.frames = act.clip.size();
  r.self_score = self_score;
  r.self_factor = self_factor;
  r.plane_reference = det->plane_reference();
  r.spatial_reference = det->spatial_reference();
  auto rivals = pr.rivals && pr.rival_ratio > 0.0 ? rival_detectors(*pr.rivals, author, act, pr, clip.rate_hz)
                                                  : std::vector<std::unique_ptr<TriggerDetector>>{};
  r.rival_gestures = rivals.size();
  std::vector<double> rival_low;  // per act frame: the lowest score of the competing gestures
  std::vector<double> fired;
  std::vector<double> scores;  // detector score per act frame (diagnostics of misses)
  std::vector<TriggerDetector::Gate> gates;
  scores.reserve(act.clip.size());
  gates.reserve(act.clip.size());
  const auto c0 = std::chrono::steady_clock::now();
  std::size_t next_ap = 0;  // teaching: the next acted AP the user has not judged yet
  for (std::size_t i = 0; i < act_trigger.frames.size(); ++i) {
    const auto& f = act_trigger.frames[i];
    if (!rivals.empty()) {
      double low = std::numeric_limits<double>::infinity();
      for (auto& rv : rivals) {
        (void)rv->push(f.t, f.v);
        if (rv->frames_since_reset() > 0) low = std::min(low, rv->last_score());
      }
      rival_low.push_back(low);
    }
    auto d = det->push(f.t, f.v);
    if (d && !rivals.empty()) {  // another gesture matched better around the match end: not this one
      double low = std::numeric_limits<double>::infinity();
      for (std::size_t j = i + 1; j-- > 0 && act_trigger.frames[j].t >= d->match_end - pr.rival_window_s;)
        low = std::min(low, rival_low[j]);
      if (low < pr.rival_ratio * d->score) {
        ++r.rival_vetoes;
        d.reset();
      }
    }
    if (d) {
      fired.push_back(d->time);
      r.detection_scores.push_back(d->score);
      r.detection_off_plane.push_back(d->off_plane);
      if (det->last_verified()) r.verified_firings.push_back(d->time);
    }
    scores.push_back(det->last_score());
    gates.push_back(det->last_gate());
    const auto& aps = act.action_points;
    while (pr.teach_misses && next_ap < aps.size() && f.t > aps[next_ap] + pr.window_s) {
      const double apt = aps[next_ap++];
      if (std::any_of(fired.begin(), fired.end(), [&](double x) { return std::abs(x - apt) <= pr.window_s; }))
        continue;  // the robot reacted
      const std::size_t history = teach_history_frames(used.curves, act_trigger.rate_hz, kTeachMaxSearchSeconds);  // as the model keeps
      const std::size_t from = i + 1 > history ? i + 1 - history : 0;
      std::vector<Vec9> recent;
      std::size_t earliest = 0;
      for (std::size_t j = from; j <= i; ++j) {
        recent.push_back(act_trigger.frames[j].v);
        if (act_trigger.frames[j].t < f.t - kTeachSearchSeconds) earliest = recent.size();
      }
      const auto m = locate_performance(used.projection, used.curves, recent, earliest, pr.trigger.min_duration_ratio,
                                        pr.trigger.max_speedup);
      // Learnt only if the group does not already match it and it ended within the search (cut of
      // its held end, it may end earlier), as AuthoringSession::teach_missed; the detector is then
      // rebuilt, re-armed. A correction that teaches nothing changes nothing.
      const double score = m ? teach_score(m->cost, pr.trigger, used.projection) : 0.0;
      const bool learn = m && m->ended_in_search && score > kTeachMinScore;
      if (learn) {
        parts.push_back(to_matrix(act_trigger, from + m->begin, from + m->end));
        r.spatial_vetoes += det->spatial_rejections();
        det = build(pca_project_joint(parts, pr.projection_consistency), act_trigger.frames[from + m->end - 1].t);
      }
      r.taught.push_back(f.t);
      r.taught_scores.push_back(score);
      r.taught_stored.push_back(learn);
    }
  }
  r.update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  r.spatial_vetoes += det->spatial_rejections();
  match_msrc12_detections(fired, act.action_points, pr.window_s, r);
  r.detections = fired;
  r.action_point_times = act.action_points;
  {
    std::vector<double> ts;
    ts.reserve(act.clip.size());
    for (const auto& f : act.clip.frames) ts.push_back(f.t + pr.trigger.confirm_s);  // when it would fire
    const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.13 * act.clip.rate_hz)));
    r.candidates = msrc12_candidates(ts, scores, fired, pr.window_s, 1.0, 3.0, half);
  }
  for (double apt : r.missed_aps) {
    double lo = std::numeric_limits<double>::infinity();
    int gt = 0, gs = 0, gl = 0;
    for (std::size_t i = 0; i < act.clip.size(); ++i)
      if (std::abs(act.clip.frames[i].t - apt) <= pr.window_s) {
        lo = std::min(lo, scores[i]);
        gt += gates[i] == TriggerDetector::Gate::Tail;
        gs += gates[i] == TriggerDetector::Gate::TooShort;
        gl += gates[i] == TriggerDetector::Gate::TooLong;
      }
    r.missed_min_score.push_back(lo);
    r.missed_gate_tail.push_back(gt);
    r.missed_gate_short.push_back(gs);
    r.missed_gate_long.push_back(gl);
  }

  if (!progress) return r;
  // Progress: each authored cycle AP_j..AP_{j+1} (j = k .. k + max(templates - 1, 1) - 1) is a
  // Synchronize group with its own estimator; the output is the mean of their estimates.
  std::vector<ProgressEstimator> ests;
  double typical = 0.0;
  for (std::size_t j = k; j < k + std::max<std::size_t>(pr.templates, 2) - 1 && j + 1 < ap.size(); ++j) {
    auto cyc = pca_project(author.clip, author.clip.index_at(ap[j]), author.clip.index_at(ap[j + 1]) + 1);
    if (!cyc) return cyc.error();
    ests.emplace_back(cyc->projection, cyc->curve, pr.progress);
    typical += ap[j + 1] - ap[j];
  }
  typical /= static_cast<double>(ests.size());
  const auto& aps = act.action_points;
  for (std::size_t j = 0; j + 1 < aps.size(); ++j) {
    const double s = aps[j], en = aps[j + 1];
    if (en - s > 2.0 * typical || en - s < 0.5 * typical) continue;  // long pause or missed annotation
    const double prev = j > 0 ? aps[j] - aps[j - 1] : typical;  // the user's last cycle
    const double tempo = msrc12_user_tempo(aps, j, typical, pr.progress_user_tempo, pr.progress_user_cycles);
    for (auto& e : ests) e.reset(tempo);
    std::vector<std::pair<double, double>> tp;
    for (std::size_t i = act.clip.index_at(s); i < act.clip.size() && act.clip.frames[i].t <= en; ++i) {
      double sum = 0.0;
      for (auto& e : ests) sum += e.push(act.clip.frames[i].v);
      tp.emplace_back(act.clip.frames[i].t, sum / static_cast<double>(ests.size()));
    }
    if (tp.empty()) continue;
    for (int q = 1; q <= 100; ++q) {
      const double t = s + (en - s) * q / 100.0;
      auto it = std::upper_bound(tp.begin(), tp.end(), t, [](double x, auto& p) { return x < p.first; });
      const double estp = it == tp.begin() ? 0.0 : std::prev(it)->second;
      r.progress_errors.push_back(std::abs(estp - q / 100.0));
      r.progress_signed.push_back(estp - q / 100.0);
      r.progress_clock_errors.push_back(std::abs(std::min(1.0, (t - s) / typical) - q / 100.0));
      r.progress_last_cycle_clock_errors.push_back(std::abs(std::min(1.0, (t - s) / prev) - q / 100.0));
    }
  }
  return r;
}

}  // namespace

Result<Msrc12PairResult> evaluate_msrc12_pair(const Msrc12Sequence& author_in, const Msrc12Sequence& act_in,
                                              const Msrc12Protocol& pr_in, double expect_anchor) {
  return evaluate_pair(author_in, act_in, pr_in, expect_anchor, true);
}

namespace {
std::size_t last_authored_ap(const Msrc12Protocol& pr, bool within) {
  const std::size_t k = pr.author_rep;
  const std::size_t last = k + std::max<std::size_t>(pr.templates, 1) - 1;
  return within ? std::max({last, k + 1, pr.within_act_after}) : last;
}
}  // namespace

Msrc12Sequence msrc12_authored_part(const Msrc12Sequence& seq, const Msrc12Protocol& pr, bool within) {
  Msrc12Sequence part{seq.id, seq.gesture, seq.person, {}, {}};
  part.clip.rate_hz = seq.clip.rate_hz;
  const std::size_t last = last_authored_ap(pr, within);
  if (last >= seq.action_points.size()) return part;
  const double cut = seq.action_points[last];
  for (const auto& f : seq.clip.frames)
    if (f.t <= cut) part.clip.frames.push_back(f);
  part.action_points.assign(seq.action_points.begin(), seq.action_points.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  return part;
}

Result<Msrc12PairResult> evaluate_msrc12_within(const Msrc12Sequence& seq, const Msrc12Protocol& pr) {
  const auto& ap = seq.action_points;
  const std::size_t k = pr.author_rep;
  const std::size_t last = last_authored_ap(pr, true);  // the last authored AP
  if (k < 1 || last + 2 >= ap.size()) return make_error(ErrorCode::OutOfRange, seq.id + ": too few action points");
  const double cut = ap[last];
  Msrc12Sequence act{seq.id, seq.gesture, seq.person, {}, {}};
  act.clip.rate_hz = seq.clip.rate_hz;
  for (const auto& f : seq.clip.frames)
    if (f.t > cut) act.clip.frames.push_back(f);
  for (double t : ap)
    if (t > cut) act.action_points.push_back(t);
  return evaluate_msrc12_pair(seq, act, pr, cut);
}

}  // namespace hrc::collaboration
