#include "tools/msrc12_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/eval_metrics.hpp"

namespace hrc::collaboration::cli {

namespace {

// "G<id>"; built with append, not operator+ on a literal (GCC 12 -Wrestrict false positive).
std::string gesture_key(int g) {
  std::string k = "G";
  k += std::to_string(g);
  return k;
}

nlohmann::json a_per_gesture_json(const Msrc12Protocol& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [g, av] : p.a_per_gesture) j[gesture_key(g)] = av;
  return j;
}

}  // namespace

nlohmann::json summarize_msrc(const std::vector<Msrc12PairResult>& rs, double window_s) {
  std::size_t aps = 0, matched = 0, fals = 0, frames = 0, in_interval = 0, taught = 0;
  double secs = 0;
  std::vector<double> err, perr, clock, last_clock, ierr;
  std::map<std::string, std::vector<double>> per_g;
  for (const auto& r : rs) {
    aps += r.action_points;
    matched += r.matched;
    fals += r.false_detections;
    taught += r.taught.size();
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
            {"false_detections", fals}, {"false_per_100_action_points", pct(fals)}, {"taught_misses", taught},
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


nlohmann::json protocol_json(const Msrc12Protocol& p) {
  return {{"a", p.trigger.a}, {"threshold", p.trigger.threshold == ThresholdMode::Absolute ? "abs" : "rel"},
          {"confirm_s", p.trigger.confirm_s}, {"min_duration_ratio", p.trigger.min_duration_ratio}, {"max_speedup", p.trigger.max_speedup}, {"tail_factor", p.trigger.tail_factor},
          {"velocity_weight", p.trigger.velocity_weight}, {"velocity_lag", p.trigger.velocity_lag}, {"velocity_tail_positions", p.trigger.velocity_tail_positions}, {"time_scales", p.trigger.time_scales}, {"adapt_max", p.trigger.adapt_max}, {"adapt_confidence", p.trigger.adapt_confidence}, {"adapt_authored_only", p.trigger.adapt_authored_only}, {"adapt_eps_factor", p.trigger.adapt_eps_factor}, {"relative_ratio", p.trigger.relative_ratio}, {"relative_max_score", p.trigger.relative_max_score}, {"relative_window_s", p.trigger.relative_window_s}, {"relative_quantile", p.trigger.relative_quantile}, {"relative_confirm_s", p.trigger.relative_confirm_s}, {"tail_from_templates", p.trigger.tail_from_templates}, {"verify_max_score", p.trigger.verify_max_score}, {"verify_a", p.trigger.verify_a}, {"verify_max_gain", p.trigger.verify_max_gain}, {"verify_confirm_s", p.trigger.verify_confirm_s}, {"expect_max_score", p.trigger.expect_max_score}, {"expect_tolerance", p.trigger.expect_tolerance}, {"expect_cycles", p.trigger.expect_cycles}, {"expect_tempo_gain", p.trigger.expect_tempo_gain}, {"rearm_overlap", p.trigger.rearm_overlap}, {"plane_max_out", p.trigger.plane_max_out}, {"rival_ratio", p.rival_ratio}, {"rival_window_s", p.rival_window_s}, {"confirm_min_gain", p.trigger.confirm_min_gain}, {"confirm_score_ref", p.trigger.confirm_score_ref}, {"confirm", p.trigger.confirm == ConfirmMode::LocalMin ? "local_min" : "spring"},
          {"template_fraction", p.template_fraction}, {"template_lead_s", p.template_lead_s}, {"template_still_share", p.template_still_share}, {"template_still_keep_s", p.template_still_keep_s}, {"template_planes", p.template_planes}, {"plane_prior_weight", p.plane_prior_weight}, {"spatial_check", p.trigger.spatial_check}, {"author_rep", p.author_rep}, {"templates", p.templates}, {"within_act_after", p.within_act_after}, {"window_s", p.window_s},
          {"monotonic_progress", p.progress.monotonic}, {"progress_exponent", p.progress.sqrt_exponent}, {"progress_smoothing", p.progress.smoothing}, {"progress_user_tempo", p.progress_user_tempo}, {"progress_user_cycles", p.progress_user_cycles}, {"centre_tau_s", p.centre_tau_s}, {"trigger_highpass_tau_s", p.trigger_highpass_tau_s}, {"trigger_normalise_tau_s", p.trigger_normalise_tau_s}, {"trigger_normalise_floor_m", p.trigger_normalise_floor_m}, {"trigger_normalise_centre", p.trigger_normalise_centre}, {"trigger_normalise_reference_m", p.trigger_normalise_reference_m}, {"a_per_gesture", a_per_gesture_json(p)},
          {"library_templates", p.library_templates}, {"library_eps_factor", p.library_eps_factor},
          {"own_templates", p.own_templates}, {"own_eps_factor", p.own_eps_factor},
          {"self_target", p.self_target}, {"self_cap", p.self_cap}, {"projection_consistency", p.projection_consistency},
          {"trigger_features", p.trigger_map ? (p.trigger_fusion ? "positions and learned embedding, fused" : "learned embedding") : "positions"},
          {"fusion_merge_s", p.fusion_merge_s}, {"fusion_require_both", p.fusion_require_both},
          {"fusion_extra_a_factor", p.fusion_extra_a_factor}, {"teach_misses", p.teach_misses}};
}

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

}  // namespace hrc::collaboration::cli
