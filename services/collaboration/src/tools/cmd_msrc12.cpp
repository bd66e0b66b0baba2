/// hrc-collab eval-msrc12: trigger detection and progress on real Kinect data (MSRC-12).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "core/eval_metrics.hpp"
#include "core/msrc12.hpp"
#include "core/msrc12_library.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"
#include "tools/defaults.hpp"

namespace hrc::collaboration::cli {

namespace {

using Pair = std::pair<const Msrc12Sequence*, const Msrc12Sequence*>;

// "G<id>"; built with append, not operator+ on a literal (GCC 12 -Wrestrict false positive).
std::string gesture_key(int g) {
  std::string k = "G";
  k += std::to_string(g);
  return k;
}

nlohmann::json summarize_msrc(const std::vector<Msrc12PairResult>& rs, double window_s) {
  std::size_t aps = 0, matched = 0, fals = 0, frames = 0, in_interval = 0;
  double secs = 0;
  std::vector<double> err, perr, clock, last_clock, ierr;
  std::map<std::string, std::vector<double>> per_g;
  for (const auto& r : rs) {
    aps += r.action_points;
    matched += r.matched;
    fals += r.false_detections;
    frames += r.frames;
    secs += r.update_seconds;
    err.insert(err.end(), r.errors_s.begin(), r.errors_s.end());
    in_interval += r.interval_detected;
    ierr.insert(ierr.end(), r.interval_errors_s.begin(), r.interval_errors_s.end());
    auto& g = per_g[gesture_key(r.gesture)];
    g.insert(g.end(), r.errors_s.begin(), r.errors_s.end());
    perr.insert(perr.end(), r.progress_errors.begin(), r.progress_errors.end());
    clock.insert(clock.end(), r.progress_clock_errors.begin(), r.progress_clock_errors.end());
    last_clock.insert(last_clock.end(), r.progress_last_cycle_clock_errors.begin(), r.progress_last_cycle_clock_errors.end());
  }
  nlohmann::json pg = nlohmann::json::object();
  for (auto& [k, v] : per_g) pg[k] = to_json(compute_stats(v), 1000.0);
  const auto pct = [&](std::size_t x) { return aps ? 100.0 * static_cast<double>(x) / static_cast<double>(aps) : 0.0; };
  return {{"pairs", rs.size()},
          {"triggers",
           {{"total", aps}, {"detected", matched}, {"detected_pct", pct(matched)}, {"window_s", window_s},
            {"false_detections", fals}, {"false_per_100_action_points", pct(fals)},
            {"error_ms", to_json(compute_stats(err), 1000.0)}, {"per_group_error_ms", pg},
            {"paper_counting",
             {{"definition", "detected if some firing falls in the AP's interval (midway to the neighbouring APs); "
                             "error of the first firing in it (GhostAR: 99.3 % detected, 95.6 % within 1 s)"},
              {"detected", in_interval}, {"detected_pct", pct(in_interval)},
              {"error_ms", to_json(compute_stats(ierr), 1000.0)}}}}},
          {"progress", {{"error_pct", to_json(compute_stats(perr), 100.0)},
                        {"clock_reference_error_pct", to_json(compute_stats(clock), 100.0)},
                        {"last_cycle_clock_reference_error_pct", to_json(compute_stats(last_clock), 100.0)}}},
          {"update", {{"frames", frames}, {"us_per_frame", frames ? 1e6 * secs / static_cast<double>(frames) : 0.0}}}};
}

std::vector<Msrc12PairResult> run(const std::vector<Pair>& pairs, const Msrc12Protocol& p, bool verbose) {
  std::vector<Msrc12PairResult> out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    auto r = pairs[i].first == pairs[i].second ? evaluate_msrc12_within(*pairs[i].first, p)
                                               : evaluate_msrc12_pair(*pairs[i].first, *pairs[i].second, p);
    if (r) out.push_back(std::move(*r));
    if (verbose && (i % 20 == 0 || i + 1 == pairs.size())) std::cerr << "\rpairs " << (i + 1) << "/" << pairs.size() << std::flush;
  }
  if (verbose) std::cerr << "\n";
  return out;
}

/// Where misses and false detections come from: misses by the lowest score near the AP and by
/// whether a firing was close (early/late, outside the window); false detections by the offset to
/// the nearest AP; the sequences with the most misses / false detections; the misses a confident
/// firing 1-2 windows away explains (msrc12_offset_misses: the annotation, not the motion, moved).
nlohmann::json diagnostics(const std::vector<Msrc12PairResult>& rs, double window_s) {
  std::size_t never_below = 0, below = 0, fired_early = 0, fired_late = 0, no_firing_near = 0;
  std::size_t f_before = 0, f_after = 0, f_far = 0, g_tail = 0, g_short = 0, g_long = 0, offset = 0;
  std::vector<std::pair<std::size_t, std::string>> worst_miss, worst_false;
  std::vector<double> min_scores;
  for (const auto& r : rs) {
    offset += msrc12_offset_misses(r, window_s);
    for (std::size_t j = 0; j < r.missed_aps.size(); ++j) {
      const double sc = r.missed_min_score[j], off = r.missed_nearest_firing_s[j];
      (sc < 1.0 ? below : never_below)++;
      if (std::isfinite(sc)) min_scores.push_back(sc);
      g_tail += r.missed_gate_tail[j] > 0;
      g_short += r.missed_gate_short[j] > 0;
      g_long += r.missed_gate_long[j] > 0;
      if (std::isnan(off) || std::abs(off) > 3.0 * window_s) ++no_firing_near;
      else (off < 0 ? fired_early : fired_late)++;
    }
    for (double off : r.false_nearest_ap_s) {
      if (std::isnan(off) || std::abs(off) > 3.0 * window_s) ++f_far;
      else (off < 0 ? f_before : f_after)++;
    }
    if (!r.missed_aps.empty()) worst_miss.emplace_back(r.missed_aps.size(), r.act);
    if (r.false_detections) worst_false.emplace_back(r.false_detections, r.act);
  }
  const auto top = [](auto v) {
    std::sort(v.begin(), v.end(), [](auto& x, auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
    nlohmann::json j = nlohmann::json::array();
    for (std::size_t i = 0; i < v.size() && i < 10; ++i) j.push_back({{"sequence", v[i].second}, {"count", v[i].first}});
    return j;
  };
  // The ceiling of any further acceptance rule on the score: accept every sub-threshold candidate
  // below S (msrc12_candidates), and count how many misses that recovers at what cost.
  nlohmann::json ceiling = nlohmann::json::array();
  std::size_t cands = 0, near_missed = 0;
  for (const auto& r : rs) {
    cands += r.candidates.size();
    for (const auto& c : r.candidates)
      near_missed += std::any_of(r.missed_aps.begin(), r.missed_aps.end(), [&](double ap) { return std::abs(c.t - ap) <= window_s; });
  }
  for (double smax : {1.2, 1.5, 2.0, 3.0}) {
    std::size_t det = 0, fals = 0;
    for (const auto& r : rs) {
      const auto acc = msrc12_accept_candidates(r.detections, r.candidates, r.action_point_times, smax, window_s);
      det += acc.detected;
      fals += acc.false_detections;
    }
    ceiling.push_back({{"accept_below_score", smax}, {"detected", det}, {"false_detections", fals}});
  }
  return {{"sub_threshold_candidates", {{"definition", "local minima (+-0.13 s) of the detector score in [1, 3) more than "
                                                      "one window from every firing, at their frame time + confirm_s"},
                                        {"count", cands}, {"within_a_window_of_a_missed_ap", near_missed},
                                        {"if_all_accepted", ceiling}}},
          {"missed", {{"never_below_threshold", never_below}, {"below_threshold_not_fired", below},
                      {"nearest_firing_early_by_1_to_3_windows", fired_early}, {"nearest_firing_late_by_1_to_3_windows", fired_late},
                      {"no_firing_within_3_windows", no_firing_near},
                      {"confident_firing_1_to_2_windows_away", offset},
                      {"end_gate_rejected_near_ap", g_tail}, {"too_short_rejected_near_ap", g_short}, {"too_long_rejected_near_ap", g_long}, {"min_score", to_json(compute_stats(min_scores), 1.0)},
                      {"sequences_with_misses", worst_miss.size()}, {"worst_sequences", top(worst_miss)}}},
          {"false", {{"before_nearest_ap", f_before}, {"after_nearest_ap", f_after}, {"farther_than_3_windows", f_far},
                     {"sequences_with_false", worst_false.size()}, {"worst_sequences", top(worst_false)}}}};
}

double score(const nlohmann::json& s) {
  const auto& t = s["triggers"];
  return msrc12_trigger_score(t["total"].get<std::size_t>(), t["detected"].get<std::size_t>(),
                              t["false_detections"].get<std::size_t>(), t["error_ms"]["mean"].get<double>());
}

nlohmann::json a_per_gesture_json(const Msrc12Protocol& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [g, av] : p.a_per_gesture) j[gesture_key(g)] = av;
  return j;
}

nlohmann::json protocol_json(const Msrc12Protocol& p) {
  return {{"a", p.trigger.a}, {"threshold", p.trigger.threshold == ThresholdMode::Absolute ? "abs" : "rel"},
          {"confirm_s", p.trigger.confirm_s}, {"min_duration_ratio", p.trigger.min_duration_ratio}, {"max_speedup", p.trigger.max_speedup}, {"tail_factor", p.trigger.tail_factor},
          {"velocity_weight", p.trigger.velocity_weight}, {"velocity_lag", p.trigger.velocity_lag}, {"velocity_tail_positions", p.trigger.velocity_tail_positions}, {"time_scales", p.trigger.time_scales}, {"adapt_max", p.trigger.adapt_max}, {"adapt_confidence", p.trigger.adapt_confidence}, {"adapt_authored_only", p.trigger.adapt_authored_only}, {"adapt_eps_factor", p.trigger.adapt_eps_factor}, {"relative_ratio", p.trigger.relative_ratio}, {"relative_max_score", p.trigger.relative_max_score}, {"relative_window_s", p.trigger.relative_window_s}, {"relative_quantile", p.trigger.relative_quantile}, {"relative_confirm_s", p.trigger.relative_confirm_s}, {"tail_from_templates", p.trigger.tail_from_templates}, {"verify_max_score", p.trigger.verify_max_score}, {"verify_a", p.trigger.verify_a}, {"verify_max_gain", p.trigger.verify_max_gain}, {"verify_confirm_s", p.trigger.verify_confirm_s}, {"expect_max_score", p.trigger.expect_max_score}, {"expect_tolerance", p.trigger.expect_tolerance}, {"expect_cycles", p.trigger.expect_cycles}, {"expect_tempo_gain", p.trigger.expect_tempo_gain}, {"rearm_overlap", p.trigger.rearm_overlap}, {"confirm_min_gain", p.trigger.confirm_min_gain}, {"confirm", p.trigger.confirm == ConfirmMode::LocalMin ? "local_min" : "spring"},
          {"template_fraction", p.template_fraction}, {"template_lead_s", p.template_lead_s}, {"author_rep", p.author_rep}, {"templates", p.templates}, {"within_act_after", p.within_act_after}, {"window_s", p.window_s},
          {"monotonic_progress", p.progress.monotonic}, {"progress_exponent", p.progress.sqrt_exponent}, {"progress_smoothing", p.progress.smoothing}, {"progress_user_tempo", p.progress_user_tempo}, {"progress_user_cycles", p.progress_user_cycles}, {"centre_tau_s", p.centre_tau_s}, {"trigger_highpass_tau_s", p.trigger_highpass_tau_s}, {"trigger_normalise_tau_s", p.trigger_normalise_tau_s}, {"trigger_normalise_floor_m", p.trigger_normalise_floor_m}, {"trigger_normalise_centre", p.trigger_normalise_centre}, {"trigger_normalise_reference_m", p.trigger_normalise_reference_m}, {"a_per_gesture", a_per_gesture_json(p)},
          {"library_templates", p.library_templates}, {"library_eps_factor", p.library_eps_factor},
          {"self_target", p.self_target}, {"self_cap", p.self_cap}, {"projection_consistency", p.projection_consistency}};
}

/// One fold of the 2-fold person split: persons alternately train and test in sorted order, the
/// train_parity-th ones (0 or 1) train. Tunes on train if asked, then scores both splits.
struct FoldRun {
  nlohmann::json report;
  std::vector<Msrc12PairResult> train, test;
  Msrc12Protocol protocol;
};

/// Held-out progress error by actual progress 1..100 %: mean signed and mean absolute (%).
nlohmann::json progress_by_actual(const std::vector<Msrc12PairResult>& rs) {
  std::vector<double> bias(100, 0.0), mae(100, 0.0);
  std::size_t cycles = 0;
  for (const auto& r : rs)
    for (std::size_t i = 0; i < r.progress_signed.size(); ++i) {
      bias[i % 100] += r.progress_signed[i];
      mae[i % 100] += r.progress_errors[i];
      if (i % 100 == 0) ++cycles;
    }
  for (int q = 0; q < 100; ++q) {
    bias[q] = cycles ? 100.0 * bias[q] / static_cast<double>(cycles) : 0.0;
    mae[q] = cycles ? 100.0 * mae[q] / static_cast<double>(cycles) : 0.0;
  }
  return {{"mean_signed_error_pct", bias}, {"mean_abs_error_pct", mae}};
}

Result<FoldRun> evaluate_fold(const Args& a, const std::filesystem::path& dir, const std::vector<Msrc12Sequence>& seqs,
                              Msrc12Protocol proto, std::size_t train_parity, double max_pairs) {
  std::map<std::pair<std::string, int>, std::vector<const Msrc12Sequence*>> by;
  std::set<std::string> persons;
  for (const auto& s : seqs) { by[{s.person, s.gesture}].push_back(&s); persons.insert(s.person); }
  std::set<std::string> train_persons;
  std::size_t idx = 0;
  for (const auto& p : persons) if (idx++ % 2 == train_parity) train_persons.insert(p);
  std::vector<Pair> train, test;
  const bool within = a.has("--within");
  for (const auto& [key, v] : by)
    for (auto* x : v)
      for (auto* y : v)
        if (within ? x == y : x != y) (train_persons.count(key.first) ? train : test).emplace_back(x, y);
  if (proto.library_templates > 0 || a.has("--tune-library")) {  // from the training persons only
    std::vector<const Msrc12Sequence*> train_seqs;
    for (const auto& s : seqs)
      if (train_persons.count(s.person)) train_seqs.push_back(&s);
    auto lib = build_msrc12_library(train_seqs, proto);
    if (!lib) return lib.error();
    std::cerr << "gesture library: " << lib->entries.size() << " repetitions of " << train_persons.size() << " train persons\n";
    proto.library = std::make_shared<const Msrc12Library>(std::move(*lib));
  }
  const auto cap = static_cast<std::size_t>(max_pairs);
  if (train.size() > cap) train.resize(cap);
  if (test.size() > cap) test.resize(cap);
  nlohmann::json tuning = nlohmann::json::array();
  if (a.has("--tune")) {  // everything below sees the training persons only
    // Runs one candidate setting on the training pairs, records it in the report and logs it.
    const auto try_setting = [&](const Msrc12Protocol& p, nlohmann::json params) {
      const auto s = summarize_msrc(run(train, p, false), p.window_s);
      const double sc = score(s);
      std::cerr << "tune";
      for (const auto& [k, v] : params.items()) std::cerr << " " << k << "=" << v;
      std::cerr << " score=" << sc << " detected=" << s["triggers"]["detected_pct"] << " false=" << s["triggers"]["false_detections"]
                << " mean_ms=" << s["triggers"]["error_ms"]["mean"] << "\n";
      params["score"] = sc;
      params["detected_pct"] = s["triggers"]["detected_pct"];
      params["false_per_100"] = s["triggers"]["false_per_100_action_points"];
      params["mean_error_ms"] = s["triggers"]["error_ms"]["mean"];
      tuning.push_back(std::move(params));
      return sc;
    };
    double best = -1e9;
    Msrc12Protocol best_p = proto;
    const std::vector<double> a_grid = {0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2};
    // Slope constraint off (0) or at most 2x / 3x faster than a template; with it on, the
    // min-duration gate may be lower or off (0).
    // --tune-quick (exploration of costlier features): R = 2 only, min duration 0 / 0.6, confirm 0.15-0.3.
    const bool quick = a.has("--tune-quick");
    // --tune-tail: the end gate's limit (tail_factor) is tuned too, over 1 / 1.5 / 2.
    const std::vector<double> tail_grid = a.has("--tune-tail") ? std::vector<double>{1.0, 1.5, 2.0} : std::vector<double>{proto.trigger.tail_factor};
    for (double tf : tail_grid)
    for (int sp : quick ? std::vector<int>{2} : std::vector<int>{0, 2, 3})
    for (double md : quick ? std::vector<double>{0.0, 0.6} : sp == 0 ? std::vector<double>{0.4, 0.5, 0.6} : std::vector<double>{0.0, 0.4, 0.6})
      for (double av : a_grid)
        for (double cs : quick ? std::vector<double>{0.15, 0.2, 0.3} : std::vector<double>{0.1, 0.15, 0.2, 0.3}) {
          Msrc12Protocol p = proto;
          p.trigger.a = av; p.trigger.confirm_s = cs; p.trigger.min_duration_ratio = md; p.trigger.max_speedup = sp;
          p.trigger.tail_factor = tf;
          const double sc = try_setting(p, {{"a", av}, {"min_duration_ratio", md}, {"max_speedup", sp}, {"confirm_s", cs}, {"tail_factor", tf}});
          if (sc > best) { best = sc; best_p = p; }
        }
    proto = best_p;
    if (a.has("--per-gesture-a")) {  // per-gesture a at the chosen confirm / min duration
      // Down to 0.3: with the global grid's lower end (0.5), G1, G9 and G11 sat at the edge.
      std::map<double, std::vector<Msrc12PairResult>> by_a;
      std::vector<double> per_gesture_grid = {0.3, 0.4};
      per_gesture_grid.insert(per_gesture_grid.end(), a_grid.begin(), a_grid.end());
      for (double av : per_gesture_grid) {
        Msrc12Protocol p = proto;
        p.trigger.a = av;
        by_a[av] = run(train, p, false);
      }
      proto.a_per_gesture = choose_per_gesture_a(by_a);
    }
    // Grid search over named axes (the first one outermost) from the chosen setting, which stays
    // unless a grid point scores higher on train; `off` names the starting point in the tuning log.
    struct Axis {
      const char* key;
      std::vector<nlohmann::json> values;
      std::function<void(Msrc12Protocol&, const nlohmann::json&)> set;
    };
    const auto tune_grid = [&](const nlohmann::json& off, const std::vector<Axis>& axes) {
      double grid_best_sc = try_setting(proto, off);
      Msrc12Protocol grid_best = proto;
      std::vector<std::size_t> at(axes.size(), 0);
      for (std::size_t i = axes.size(); i > 0;) {
        Msrc12Protocol p = proto;
        nlohmann::json keys = nlohmann::json::object();
        for (std::size_t k = 0; k < axes.size(); ++k) {
          axes[k].set(p, axes[k].values[at[k]]);
          keys[axes[k].key] = axes[k].values[at[k]];
        }
        const double sc = try_setting(p, keys);
        if (sc > grid_best_sc) { grid_best_sc = sc; grid_best = p; }
        for (i = axes.size(); i > 0 && ++at[i - 1] == axes[i - 1].values.size(); --i) at[i - 1] = 0;  // odometer
      }
      proto = grid_best;
    };
    if (a.has("--tune-self"))  // self-calibrated threshold on top of per-gesture a (T = 0: off)
      tune_grid({{"self_target", proto.self_target}},
                {{"self_target", {0.3, 0.4, 0.5, 0.6}, [](auto& p, const auto& v) { p.self_target = v; }},
                 {"self_cap", {1.25, 1.5, 2.0}, [](auto& p, const auto& v) { p.self_cap = v; }}});
    if (a.has("--tune-confirm-gain"))  // the confirmation's minimum gain at the chosen setting (0: off)
      tune_grid({{"confirm_min_gain", proto.trigger.confirm_min_gain}},
                {{"confirm_min_gain", {0.02, 0.05, 0.1}, [](auto& p, const auto& v) { p.trigger.confirm_min_gain = v; }}});
    if (a.has("--tune-rearm"))  // re-arming with overlap at the chosen setting (0: off)
      tune_grid({{"rearm_overlap", proto.trigger.rearm_overlap}},
                {{"rearm_overlap", {0.25, 0.4, 0.55}, [](auto& p, const auto& v) { p.trigger.rearm_overlap = v; }}});
    if (a.has("--tune-adapt"))  // online template adaptation at the chosen setting (M = 0: off)
      tune_grid({{"adapt_max", proto.trigger.adapt_max}, {"adapt_confidence", proto.trigger.adapt_confidence}},
                {{"adapt_max", {1, 2, 3}, [](auto& p, const auto& v) { p.trigger.adapt_max = v.template get<int>(); }},
                 {"adapt_confidence", {0.3, 0.6, 1.0}, [](auto& p, const auto& v) { p.trigger.adapt_confidence = v; }},
                 {"adapt_authored_only", {false, true}, [](auto& p, const auto& v) { p.trigger.adapt_authored_only = v; }},
                 {"adapt_eps_factor", {1.0, 0.7}, [](auto& p, const auto& v) { p.trigger.adapt_eps_factor = v; }}});
    if (a.has("--tune-relative"))  // relative acceptance at the chosen setting (rho = 0: off)
      // S_max = 2 (1.5 / 2.5 / 3 gave the same or nearly the same train figures in exploration).
      tune_grid({{"relative_ratio", proto.trigger.relative_ratio}},
                {{"relative_ratio", {0.5, 0.6, 0.7, 0.8},
                  [](auto& p, const auto& v) { p.trigger.relative_ratio = v; p.trigger.relative_max_score = 2.0; }},
                 {"relative_quantile", {0.5, 0.75, 0.9}, [](auto& p, const auto& v) { p.trigger.relative_quantile = v; }},
                 {"relative_window_s", {3.0, 6.0}, [](auto& p, const auto& v) { p.trigger.relative_window_s = v; }},
                 {"relative_confirm_s", {0.5, 0.8}, [](auto& p, const auto& v) { p.trigger.relative_confirm_s = v; }}});
    if (a.has("--tune-expect"))  // expected-time acceptance at the chosen setting (S = 0: off)
      tune_grid({{"expect_max_score", proto.trigger.expect_max_score}},
                {{"expect_max_score", {1.3, 1.6, 2.0}, [](auto& p, const auto& v) { p.trigger.expect_max_score = v; }},
                 {"expect_tolerance", {0.1, 0.2, 0.3}, [](auto& p, const auto& v) { p.trigger.expect_tolerance = v; }},
                 {"expect_cycles", {1, 3}, [](auto& p, const auto& v) { p.trigger.expect_cycles = v.template get<int>(); }},
                 {"expect_tempo_gain", {0.0, 0.3, 0.6}, [](auto& p, const auto& v) { p.trigger.expect_tempo_gain = v; }}});
    if (a.has("--tune-library"))  // gesture library last, on top of everything chosen above (M = 0: off)
      tune_grid({{"library_templates", proto.library_templates}},
                {{"library_templates", {1, 2, 4}, [](auto& p, const auto& v) { p.library_templates = v.template get<std::size_t>(); }},
                 {"library_eps_factor", {0.6, 0.8, 1.0}, [](auto& p, const auto& v) { p.library_eps_factor = v; }}});
    // Progress: smoothing x the user's tempo (weight w on the mean of the last N acted cycles;
    // w = 0: the authored tempo): lowest mean error on train.
    double best_prog = 1e9;
    for (double sm : {0.0, 0.2, 0.4, 0.8, 1.2})
      for (auto [w, n] : std::vector<std::pair<double, std::size_t>>{{0.0, 1}, {0.5, 1}, {0.5, 3}, {0.5, 10}, {1.0, 1}, {1.0, 3}, {1.0, 10}}) {
        if (sm == 0.0 && w > 0.0) continue;  // the tempo only starts the smoothing tracker
        Msrc12Protocol p = proto;
        p.progress.smoothing = sm;
        p.progress_user_tempo = w;
        p.progress_user_cycles = n;
        const double e = summarize_msrc(run(train, p, false), p.window_s)["progress"]["error_pct"]["mean"].get<double>();
        tuning.push_back({{"progress_smoothing", sm}, {"progress_user_tempo", w}, {"progress_user_cycles", n},
                          {"progress_error_mean_pct", e}});
        std::cerr << "tune progress smoothing=" << sm << " user_tempo=" << w << " user_cycles=" << n << " error=" << e << "\n";
        if (e < best_prog) { best_prog = e; proto.progress.smoothing = sm; proto.progress_user_tempo = w; proto.progress_user_cycles = n; }
      }
  }
  std::cerr << "fold " << (train_parity + 1) << ": " << train.size() << " train pairs, " << test.size() << " test pairs\n";
  auto rtrain = run(train, proto, true);
  auto rtest = run(test, proto, true);
  nlohmann::json report{{"command", "eval-msrc12"}, {"dataset", dir.string()}, {"params", protocol_json(proto)},
                        {"split", train_parity ? "persons alternately test/train in sorted order (--swap-split)" : "persons alternately train/test in sorted order"},
                        {"protocol", within ? "within: author from the first repetitions of a sequence, act with its later ones"
                                            : "cross: author from sequence A, act with the other sequence B of that person and gesture"},
                        {"train", summarize_msrc(rtrain, proto.window_s)}, {"test", summarize_msrc(rtest, proto.window_s)}};
  if (!tuning.empty()) report["tuning"] = tuning;
  std::vector<double> es;
  for (const auto& r : rtest) for (double e : r.errors_s) es.push_back(1000.0 * e);
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  const auto pairs_json = [](const std::vector<Msrc12PairResult>& rs) {  // to see where misses come from
    nlohmann::json per_pair = nlohmann::json::array();
    for (const auto& r : rs)
      per_pair.push_back({{"author", r.author}, {"act", r.act}, {"action_points", r.action_points},
                          {"matched", r.matched}, {"false_detections", r.false_detections},
                          {"detections_s", r.detections}, {"detection_scores", r.detection_scores}, {"missed_s", r.missed_aps},
                          {"missed_min_score", r.missed_min_score}, {"missed_nearest_firing_s", r.missed_nearest_firing_s},
                          {"missed_end_gate_frames", r.missed_gate_tail}, {"missed_too_short_frames", r.missed_gate_short},
                          {"false_s", r.false_firings}, {"false_nearest_ap_s", r.false_nearest_ap_s},
                          {"verified_s", r.verified_firings},
                          {"self_score", std::isfinite(r.self_score) ? nlohmann::json(r.self_score) : nlohmann::json(nullptr)},
                          {"self_factor", r.self_factor}});
    return per_pair;
  };
  report["test_pairs"] = pairs_json(rtest);
  report["train_pairs"] = pairs_json(rtrain);
  report["train_diagnostics"] = diagnostics(rtrain, proto.window_s);
  report["test_diagnostics"] = diagnostics(rtest, proto.window_s);
  report["test_progress_by_actual_pct"] = progress_by_actual(rtest);
  return FoldRun{std::move(report), std::move(rtrain), std::move(rtest), std::move(proto)};
}

}  // namespace

int cmd_eval_msrc12(int argc, char** argv) {
  const std::vector<std::string> vf = {"--report", "--png", "--a", "--confirm", "--threshold", "--fraction", "--lead", "--rep", "--window", "--max-pairs", "--centre-tau", "--templates", "--min-duration", "--progress-exp", "--progress-smooth", "--max-speedup", "--velocity", "--velocity-lag", "--time-scales", "--tail-factor", "--adapt", "--adapt-confidence", "--adapt-eps", "--relative", "--relative-max", "--relative-window", "--relative-quantile", "--relative-confirm", "--trigger-highpass", "--trigger-normalise", "--normalise-floor", "--normalise-centre", "--tail-learned", "--verify", "--verify-a", "--verify-gain", "--verify-confirm", "--expect", "--expect-tolerance", "--expect-cycles", "--expect-tempo", "--library", "--library-eps", "--progress-user-tempo", "--progress-user-cycles", "--rearm-overlap", "--confirm-gain", "--self-target", "--self-cap", "--act-after", "--consistency"};
  auto a = parse_args(argc, argv, 2, vf, {"--json", "--help", "--tune", "--tune-quick", "--tune-tail", "--tune-adapt", "--tune-relative", "--tune-expect", "--tune-library", "--tune-rearm", "--tune-confirm-gain", "--tune-self", "--swap-split", "--two-fold", "--adapt-authored-only", "--velocity-tail-positions", "--spring-confirm", "--no-monotonic", "--within", "--per-gesture-a"});
  if (!a) { std::cerr << "error: " << a.error().message << "\n"; return kExitUsage; }
  if (a->has("--help") || a->positional.size() != 1) {
    (a->has("--help") ? std::cout : std::cerr)
        << "usage: hrc-collab eval-msrc12 <dir> [--json] [--report out.json] [--png out.png] [--tune]\n"
           "  [--within] [--templates K] [--per-gesture-a] [--a X] [--threshold rel|abs] [--confirm S]\n"
           "  [--spring-confirm] [--min-duration R] [--max-speedup R] [--fraction F] [--rep K] [--window S] [--max-pairs N]\n"
           "  [--no-monotonic] [--progress-exp E] [--progress-smooth T] [--progress-user-tempo W [--progress-user-cycles N]]\n"
           "  [--centre-tau S]\n"
           "  --progress-smooth T: alpha-beta tracking of the progress, time constant T x the cycle, [0, 2] (0 = off)\n"
           "  --progress-user-tempo W: with T > 0, each acted cycle's tracker starts at (authored cycle / U)^W x\n"
           "    the authored tempo, U the mean of the user's last N acted cycles (--progress-user-cycles, default 1,\n"
           "    [1, 20]); [0, 1] (default 0: the authored tempo); --tune chooses T, W and N on train\n"
           "  [--velocity W] [--velocity-lag L] [--time-scales s1,s2,..] [--adapt M] [--adapt-confidence C] [--tune-adapt]\n"
           "  --adapt M: online template adaptation, up to M fired matches become extra templates (0 = off)\n"
           "  --adapt-confidence C: adopt a fired match only if its score d / eps <= C (default 1)\n"
           "  --adapt-authored-only: adopt only firings of an authored template (no chains)\n"
           "  --adapt-eps F: eps of an adapted template = F x the authored rule's (default 1)\n"
           "  --tune-adapt: with --tune, also choose adaptation on train after per-gesture a: off or M 1-3 x C 0.3 / 0.6 / 1 x authored-only x eps factor 1 / 0.7\n"
           "  [--relative RHO] [--relative-max S] [--relative-window W] [--relative-quantile Q] [--relative-confirm C]\n"
           "  [--tune-relative] [--trigger-highpass T] [--trigger-normalise T [--normalise-floor F] [--normalise-centre 0|1]]\n"
           "  [--tail-learned F] [--verify S [--verify-a A] [--verify-gain G] [--verify-confirm C]]\n"
           "  --verify S: second chance for near misses, 0 = off: a local minimum rejected only because its\n"
           "    score is in [1, S) (duration gates passed) is checked once: the matched stretch and each\n"
           "    template, each centred on its mean and scaled by its RMS radius (stretch / template radius\n"
           "    clamped to [1/G, G]), fire if DTW / template length <= A and the path's mean cost over the\n"
           "    template tail <= --tail-factor x A; S in (1, 10]\n"
           "  --verify-a A: verification limit, (0, 10] (default 0.5)\n"
           "  --verify-gain G: largest amplitude ratio normalised away, [1, 10] (default 2)\n"
           "  --verify-confirm C: the check waits max(--confirm, C) s without improvement, [0, 2] (default 0)\n"
           "  [--expect S [--expect-tolerance D] [--expect-cycles C] [--expect-tempo G]] [--tune-expect] [--lead S] [--swap-split | --two-fold]\n"
           "  [--library M [--library-eps F]] [--tune-library]\n"
           "  --library M: gesture library, 0 = off: each group also gets the M other persons' authored\n"
           "    repetitions of its gesture nearest (DTW) to its own templates, one per person, from the train\n"
           "    persons only (never the author's own person), [0, 10]\n"
           "  --library-eps F: eps and end-gate limit of a library template = F x the rule's, (0, 2] (default 0.8)\n"
           "  --tune-library: with --tune, also choose it on train, last (after per-gesture a, --tune-adapt,\n"
           "    --tune-relative, --tune-expect): off or M 1 / 2 / 4 x F 0.6 / 0.8 / 1\n"
           "  [--act-after J] (--within: act only after action point J (0-based), or the last authored one if\n"
           "    later, so runs with different --templates act on the same repetitions; [0, 20], default 0)\n"
           "  [--self-target T [--self-cap C]] [--tune-self]\n"
           "  --self-target T: self-calibrated threshold, 0 = off: a is multiplied by clamp(s / T, 1/C, C),\n"
           "    s = the median score of each authored repetition against the others (so a held-out authored\n"
           "    repetition scores T); needs --templates >= 2; T in [0, 1]\n"
           "  --self-cap C: largest factor either way, [1, 4] (default 1.5)\n"
           "  --tune-self: with --tune, also choose it on train right after per-gesture a: off or T 0.3 / 0.4 /\n"
           "    0.5 / 0.6 x C 1.25 / 1.5 / 2\n"
           "  [--consistency W]: trigger projection, 0 = PCA (default); (0, 1]: the axes that maximise the\n"
           "    authored repetitions' variance relative to how they differ from one another (DTW-aligned);\n"
           "    needs --templates >= 2\n"
           "  [--confirm-gain G] [--tune-confirm-gain] [--rearm-overlap Q] [--tune-rearm]\n"
           "  --confirm-gain G: a lower score restarts the confirmation wait only if below (1 - G) x the\n"
           "    candidate's, [0, 0.5] (default 0: any improvement)\n"
           "  --tune-confirm-gain: with --tune, also choose it on train after per-gesture a: off or 0.02 / 0.05 / 0.1\n"
           "  --rearm-overlap Q: after a firing, a later match may start up to Q x the fired match's length\n"
           "    before its end (0 = off: only after the firing), [0, 0.9]\n"
           "  --tune-rearm: with --tune, also choose it on train right after per-gesture a: off or 0.25 / 0.4 / 0.55\n"
           "  --lead S: each trigger template ends S s before its action point, so the detector fires about\n"
           "    that much earlier (anticipation), [0, 0.5] (default 0)\n"
           "  --expect S: expected-time acceptance, 0 = off: also accept a local minimum with score in [1, S)\n"
           "    whose match ends within D x P of anchor + k x P (k = 1..C; P = the mean authored repetition,\n"
           "    anchor = the last firing, at first the last authored action point with --within); the end\n"
           "    gate's limit is scaled the same way and it waits max(--confirm, --relative-confirm); S in (1, 10]\n"
           "  --expect-tolerance D: half-width of a window as a fraction of P, (0, 0.5] (default 0.15)\n"
           "  --expect-cycles C: windows after the anchor, [1, 10] (default 2)\n"
           "  --expect-tempo G: tempo tracking, [0, 1] (default 0 = off): a firing k periods (+-0.35) after\n"
           "    the anchor moves P towards its interval / k with gain G (P stays in [0.5, 2] x the authored P)\n"
           "  --tune-expect: with --tune, also choose it on train after per-gesture a (and --tune-adapt,\n"
           "    --tune-relative): off or S 1.3 / 1.6 / 2 x D 0.1 / 0.2 / 0.3 x C 1 / 3 x G 0 / 0.3 / 0.6\n"
           "  --relative RHO: relative (prominence) acceptance, 0 = off: also accept a local minimum with score\n"
           "    1 <= s < S when s <= RHO x B, B = the Q-quantile of the detector's own score over the last W s\n"
           "    (the end gate's limit is scaled the same way); RHO in [0, 1)\n"
           "  --relative-max S: highest score accepted relatively, (1, 10] (default 2)\n"
           "  --relative-window W: baseline window in seconds, [0.5, 60] (default 4)\n"
           "  --relative-quantile Q: baseline quantile, [0.05, 0.95] (default 0.5, the running median)\n"
           "  --relative-confirm S: a relatively accepted candidate fires after max(--confirm, S) s without\n"
           "    improvement, [0, 2] (default 0.5)\n"
           "  --tune-relative: with --tune, also choose relative acceptance on train after per-gesture a (and\n"
           "    --tune-adapt): off or RHO 0.5-0.8 x Q 0.5 / 0.75 / 0.9 x W 3 / 6 s x relative confirm 0.5 / 0.8 s, S = 2\n"
           "  --velocity W: velocity (first-difference) features alongside positions, weight W (0 = off)\n"
           "  --velocity-tail-positions: with --velocity, the end gate uses the position cost alone\n"
           "  --tail-learned F: end gate limit of each template >= F x the largest tail cost of another authored\n"
           "    template matched against it (0 = off)\n"
           "  --tune-tail: also tune the end gate's limit --tail-factor (1 / 1.5 / 2; default 1)\n"
           "  --tune-quick: smaller grid (max speed-up 2, min duration 0 / 0.6, confirm 0.15 / 0.2 / 0.3)\n"
           "  --time-scales: extra templates resampled to s x length (e.g. 0.5,0.7,1.4)\n"
           "  --trigger-highpass T: the trigger detector sees each feature minus its causal moving average\n"
           "    (time constant T s; templates and stream alike; progress unchanged); 0 = off\n"
           "  --trigger-normalise T: the trigger detector sees amplitude-normalised features: each frame's\n"
           "    deviation from its causal moving mean (time constant T s) x 0.15 m / max(RMS deviation, F)\n"
           "    (templates and stream alike, after --trigger-highpass; progress unchanged); 0 = off\n"
           "  --normalise-floor F: amplitude floor in metres, [0.001, 1] (default 0.05): caps the gain on still stretches\n"
           "  --normalise-centre 0|1: 1 = also remove the moving mean (the posture offset); default 0\n"
           "  --centre-tau S: body-centred features (hands - head, head - EMA(head, S)); 0 = raw\n"
           "Protocol (cross, default): for each person and gesture with two sequences A, B: author a\n"
           "trigger from repetitions K.. K+templates-1 of A (each ending at its action point, starting F x\n"
           "the previous action-point interval earlier) and act with all of B. --within: author from the\n"
           "first repetitions of a sequence and act with its later ones (the paper's setting). A detection\n"
           "within --window s (default 1) of an action point matches it, others are false detections.\n"
           "Persons are split in two: train (1st, 3rd, ... in sorted order) and test (--swap-split: the other\n"
           "way round, the second fold of a 2-fold check); --tune grid-searches\n"
           "a, confirm, min duration, max speed-up (and with --per-gesture-a one a per gesture, 0.3-1.2) and the progress\n"
           "smoothing and user tempo on train only; figures are reported for both splits.\n"
           "--two-fold runs both folds one after the other (each tuned on its own train half) and reports, as\n"
           "\"test\", the two held-out halves pooled: every person held out once; \"folds\" keeps each fold's report.\n";
    return a->has("--help") ? kExitOk : kExitUsage;
  }
  Msrc12Protocol proto = msrc12_defaults();
  struct NumFlag { const char* flag; double* dst; double lo, hi; };
  double rep = static_cast<double>(proto.author_rep);
  double max_pairs = 1e9;
  double templates = static_cast<double>(proto.templates);
  double speedup = static_cast<double>(proto.trigger.max_speedup);
  double vlag = static_cast<double>(proto.trigger.velocity_lag);
  double adapt = static_cast<double>(proto.trigger.adapt_max);
  double expect_cycles = static_cast<double>(proto.trigger.expect_cycles);
  double norm_centre = proto.trigger_normalise_centre ? 1.0 : 0.0;
  double library = static_cast<double>(proto.library_templates);
  double user_cycles = static_cast<double>(proto.progress_user_cycles);
  double act_after = static_cast<double>(proto.within_act_after);
  for (auto nf : {NumFlag{"--a", &proto.trigger.a, 1e-6, 100}, NumFlag{"--confirm", &proto.trigger.confirm_s, 0, 2},
                  NumFlag{"--fraction", &proto.template_fraction, 0.05, 1}, NumFlag{"--lead", &proto.template_lead_s, 0, 0.5}, NumFlag{"--rep", &rep, 1, 8},
                  NumFlag{"--window", &proto.window_s, 0.05, 5}, NumFlag{"--max-pairs", &max_pairs, 1, 1e9}, NumFlag{"--centre-tau", &proto.centre_tau_s, 0, 600}, NumFlag{"--trigger-highpass", &proto.trigger_highpass_tau_s, 0, 600},
                  NumFlag{"--trigger-normalise", &proto.trigger_normalise_tau_s, 0, 600}, NumFlag{"--normalise-floor", &proto.trigger_normalise_floor_m, 0.001, 1}, NumFlag{"--normalise-centre", &norm_centre, 0, 1}, NumFlag{"--tail-learned", &proto.trigger.tail_from_templates, 0, 10},
                  NumFlag{"--templates", &templates, 1, 20}, NumFlag{"--max-speedup", &speedup, 0, 10},
                  NumFlag{"--velocity", &proto.trigger.velocity_weight, 0, 10}, NumFlag{"--tail-factor", &proto.trigger.tail_factor, 0.01, 10}, NumFlag{"--velocity-lag", &vlag, 1, 10},
                  NumFlag{"--adapt", &adapt, 0, 10}, NumFlag{"--adapt-confidence", &proto.trigger.adapt_confidence, 1e-6, 1},
                  NumFlag{"--adapt-eps", &proto.trigger.adapt_eps_factor, 1e-6, 1},
                  NumFlag{"--relative", &proto.trigger.relative_ratio, 0, 0.999},
                  NumFlag{"--relative-max", &proto.trigger.relative_max_score, 1.001, 10},
                  NumFlag{"--relative-window", &proto.trigger.relative_window_s, 0.5, 60},
                  NumFlag{"--relative-quantile", &proto.trigger.relative_quantile, 0.05, 0.95},
                  NumFlag{"--relative-confirm", &proto.trigger.relative_confirm_s, 0, 2},
                  NumFlag{"--verify", &proto.trigger.verify_max_score, 0, 10},
                  NumFlag{"--verify-a", &proto.trigger.verify_a, 1e-6, 10},
                  NumFlag{"--verify-gain", &proto.trigger.verify_max_gain, 1, 10},
                  NumFlag{"--verify-confirm", &proto.trigger.verify_confirm_s, 0, 2},
                  NumFlag{"--expect", &proto.trigger.expect_max_score, 0, 10},
                  NumFlag{"--expect-tolerance", &proto.trigger.expect_tolerance, 1e-6, 0.5},
                  NumFlag{"--expect-cycles", &expect_cycles, 1, 10},
                  NumFlag{"--expect-tempo", &proto.trigger.expect_tempo_gain, 0, 1},
                  NumFlag{"--progress-user-tempo", &proto.progress_user_tempo, 0, 1}, NumFlag{"--progress-user-cycles", &user_cycles, 1, 20},
                  NumFlag{"--library", &library, 0, 10}, NumFlag{"--library-eps", &proto.library_eps_factor, 1e-6, 2},
                  NumFlag{"--min-duration", &proto.trigger.min_duration_ratio, 0, 1},
                  NumFlag{"--rearm-overlap", &proto.trigger.rearm_overlap, 0, 0.9},
                  NumFlag{"--confirm-gain", &proto.trigger.confirm_min_gain, 0, 0.5},
                  NumFlag{"--act-after", &act_after, 0, 20}, NumFlag{"--self-target", &proto.self_target, 0, 1}, NumFlag{"--self-cap", &proto.self_cap, 1, 4}, NumFlag{"--consistency", &proto.projection_consistency, 0, 1},
                  NumFlag{"--progress-exp", &proto.progress.sqrt_exponent, 0, 1},
                  NumFlag{"--progress-smooth", &proto.progress.smoothing, 0, 2}}) {
    auto v = number_flag(*a, nf.flag, *nf.dst, nf.lo, nf.hi);
    if (!v) { std::cerr << "error: " << v.error().message << "\n"; return kExitUsage; }
    *nf.dst = *v;
  }
  proto.author_rep = static_cast<std::size_t>(rep);
  proto.templates = static_cast<std::size_t>(templates);
  proto.trigger.max_speedup = static_cast<int>(speedup);
  proto.trigger.velocity_lag = static_cast<int>(vlag);
  proto.trigger.adapt_max = static_cast<int>(adapt);
  proto.trigger.expect_cycles = static_cast<int>(expect_cycles);
  proto.library_templates = static_cast<std::size_t>(library);
  proto.progress_user_cycles = static_cast<std::size_t>(user_cycles);
  proto.within_act_after = static_cast<std::size_t>(act_after);
  if (act_after != std::floor(act_after) || (act_after > 0 && !a->has("--within"))) {
    std::cerr << "error: option --act-after = '" << *a->get("--act-after") << "' must be a whole number, with --within\n";
    return kExitUsage;
  }
  if ((proto.self_target > 0.0 || a->has("--tune-self")) && proto.templates < 2) {
    std::cerr << "error: option --self-target / --tune-self needs --templates >= 2 (is " << proto.templates
              << "): the calibration matches each authored repetition against the others\n";
    return kExitUsage;
  }
  if (proto.projection_consistency > 0.0 && proto.templates < 2) {
    std::cerr << "error: option --consistency needs --templates >= 2 (is " << proto.templates
              << "): it compares the authored repetitions with one another\n";
    return kExitUsage;
  }
  if (norm_centre != 0.0 && norm_centre != 1.0) {
    std::cerr << "error: option --normalise-centre = '" << *a->get("--normalise-centre") << "' must be 0 or 1\n";
    return kExitUsage;
  }
  proto.trigger_normalise_centre = norm_centre == 1.0;
  if (proto.trigger.verify_max_score != 0.0 && !(proto.trigger.verify_max_score > 1.0)) {
    std::cerr << "error: option --verify = '" << *a->get("--verify") << "' must be 0 (off) or in (1, 10]\n";
    return kExitUsage;
  }
  if (proto.trigger.expect_max_score != 0.0 && !(proto.trigger.expect_max_score > 1.0)) {
    std::cerr << "error: option --expect = '" << *a->get("--expect") << "' must be 0 (off) or in (1, 10]\n";
    return kExitUsage;
  }
  if (auto ts = a->get("--time-scales")) {
    std::stringstream ss(*ts);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !(v >= 0.25) || v > 4.0) {
        std::cerr << "error: option --time-scales: '" << cell << "' is not a number in [0.25, 4]\n";
        return kExitUsage;
      }
      proto.trigger.time_scales.push_back(v);
    }
  }
  if (auto th = a->get("--threshold")) {
    if (*th != "rel" && *th != "abs") { std::cerr << "error: option --threshold = '" << *th << "' (allowed: rel, abs)\n"; return kExitUsage; }
    proto.trigger.threshold = *th == "abs" ? ThresholdMode::Absolute : ThresholdMode::RelativeToSpread;
  }
  if (a->has("--spring-confirm")) proto.trigger.confirm = ConfirmMode::Spring;
  if (a->has("--velocity-tail-positions")) proto.trigger.velocity_tail_positions = true;
  if (a->has("--adapt-authored-only")) proto.trigger.adapt_authored_only = true;
  if (a->has("--no-monotonic")) proto.progress.monotonic = false;
  const bool two_fold = a->has("--two-fold");
  if (two_fold && a->has("--swap-split")) {
    std::cerr << "error: --two-fold runs both folds; it cannot be combined with --swap-split\n";
    return kExitUsage;
  }
  const std::filesystem::path dir = a->positional[0];
  if (!std::filesystem::exists(dir / "sequences.csv")) {
    std::cerr << "error: " << (dir / "sequences.csv").string() << " not found (expected the msrc12-head-hands layout)\n";
    return kExitUsage;
  }
  auto seqs = load_msrc12(dir, [](std::size_t i, std::size_t n) {
    if (i % 25 == 0 || i + 1 == n) std::cerr << "\rloading " << (i + 1) << "/" << n << std::flush;
  });
  std::cerr << "\n";
  if (!seqs) { std::cerr << "error: " << seqs.error().message << "\n"; return kExitUsage; }
  std::vector<FoldRun> folds;
  for (std::size_t parity : two_fold ? std::vector<std::size_t>{0, 1} : std::vector<std::size_t>{a->has("--swap-split") ? 1u : 0u}) {
    auto f = evaluate_fold(*a, dir, *seqs, proto, parity, max_pairs);
    if (!f) { std::cerr << "error: " << f.error().message << "\n"; return kExitUsage; }
    folds.push_back(std::move(*f));
  }
  const auto fold_text = [](const FoldRun& f) {
    std::ostringstream t;
    t << "eval-msrc12 a=" << f.protocol.trigger.a << " fraction=" << f.protocol.template_fraction << " confirm_s=" << f.protocol.trigger.confirm_s << "\n"
      << "train (" << f.train.size() << " pairs):\n" << describe(f.report["train"])
      << "test (" << f.test.size() << " pairs):\n" << describe(f.report["test"]);
    return t.str();
  };
  if (!two_fold) return finish_report(*a, folds[0].report, fold_text(folds[0]));
  // Both folds: every person is held out once; the pooled held-out figures are the headline.
  std::vector<Msrc12PairResult> pooled = folds[0].test;
  pooled.insert(pooled.end(), folds[1].test.begin(), folds[1].test.end());
  const double window_s = folds[0].protocol.window_s;
  const bool within = a->has("--within");
  nlohmann::json report{{"command", within ? "eval-msrc12 --two-fold --within" : "eval-msrc12 --two-fold (cross)"}, {"dataset", dir.string()},
                        {"protocol", folds[0].report["protocol"]},
                        {"split", "2-fold over persons: each fold tunes on one half (alternate persons in sorted order) and "
                                  "is scored on the other; \"test\" pools both held-out halves, so every person is held out once"},
                        {"test", summarize_msrc(pooled, window_s)}, {"test_diagnostics", diagnostics(pooled, window_s)},
                        {"test_progress_by_actual_pct", progress_by_actual(pooled)}, {"folds", nlohmann::json::array()}};
  std::vector<double> es;
  for (auto& f : folds) {
    for (double e : f.report["samples"]["trigger_abs_error_ms_test"]) es.push_back(e);
    f.report.erase("samples");
    report["folds"].push_back(f.report);
  }
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  std::ostringstream text;
  for (std::size_t i = 0; i < folds.size(); ++i) text << "fold " << (i + 1) << ": " << fold_text(folds[i]);
  text << "both folds, held out (" << pooled.size() << " pairs, every person once):\n" << describe(report["test"]);
  return finish_report(*a, report, text.str());
}

}  // namespace hrc::collaboration::cli
