#include "model_config.hpp"

namespace hrc::collaboration {

void read_model_config(config::Reader& cfg, const std::string& prefix, ModelConfig& m) {
  const auto key = [&](const char* k) { return prefix + "." + k; };
  auto& t = m.trigger;
  cfg.read(key("a"), t.a, 1e-6, 100.0);
  std::string threshold = t.threshold == ThresholdMode::Absolute ? "absolute" : "relative";
  std::string confirm = t.confirm == ConfirmMode::Spring ? "spring" : "local_min";
  cfg.read_choice(key("threshold"), threshold, {"relative", "absolute"});
  cfg.read_choice(key("confirm"), confirm, {"local_min", "spring"});
  t.threshold = threshold == "absolute" ? ThresholdMode::Absolute : ThresholdMode::RelativeToSpread;
  t.confirm = confirm == "spring" ? ConfirmMode::Spring : ConfirmMode::LocalMin;
  cfg.read(key("confirm_s"), t.confirm_s, 0.0, 2.0);
  // A confident candidate waits confirm_s x score / R (README "Beyond the paper" 18): 0 = off, else (0, 1].
  cfg.read(key("confirm_score_ref"), t.confirm_score_ref, 0.0, 1.0);
  cfg.read(key("min_duration_ratio"), t.min_duration_ratio, 0.0, 1.0);
  cfg.read(key("max_duration_ratio"), t.max_duration_ratio, 1.0, 100.0);
  // Slope constraint (README "Beyond the paper" 9): 0 = off, else a match may be at most R x
  // faster than the template. An integer: "2.5" is rejected by the reader ("not a number in 0..10").
  cfg.read(key("max_speedup"), t.max_speedup, 0, 10);
  cfg.read(key("tail_fraction"), t.tail_fraction, 0.0, 1.0);
  cfg.read(key("tail_factor"), t.tail_factor, 1e-6, 10.0);
  // Out-of-plane gate (README "Beyond the paper" 20): 0 = off, else reject a match whose motion lies
  // more than this share further outside the group's plane than its authored performances', [0, 1].
  cfg.read(key("plane_max_out"), t.plane_max_out, 0.0, 1.0);
  // Spatial check (README "Beyond the paper" 21): 0 = off, else a match must lie, in all 9
  // coordinates, within this factor x the group's performances' own spread of the nearest, [0, 10].
  cfg.read(key("spatial_check"), t.spatial_check, 0.0, 10.0);
  // Expected-time acceptance (README "Beyond the paper" 13): 0 = off, else in (1, 10].
  cfg.read(key("expect_max_score"), t.expect_max_score, 0.0, 10.0);
  cfg.read(key("expect_tolerance"), t.expect_tolerance, 1e-6, 0.5);
  cfg.read(key("expect_cycles"), t.expect_cycles, 1, 10);
  cfg.read(key("monotonic_progress"), m.progress.monotonic);
  cfg.read(key("sqrt_exponent"), m.progress.sqrt_exponent, 0.0, 1.0);
  cfg.read(key("sync_complete"), m.sync_complete, 0.01, 1.0);
  cfg.read(key("lookahead_trigger"), m.lookahead_trigger);
  cfg.read(key("resample_stream"), m.resample_stream);
  // Tracking loss (README "Beyond the paper" 17): gaps are bridged; longer than max_gap_s, reported.
  cfg.read(key("max_gap_s"), m.max_gap_s, 1e-3, 10.0);
  cfg.read(key("max_bridge_s"), m.max_bridge_s, 1e-3, 60.0);
  std::string gap = m.gap_policy == GapPolicy::Hold ? "hold" : "bridge";
  cfg.read_choice(key("gap_policy"), gap, {"bridge", "hold"});
  m.gap_policy = gap == "hold" ? GapPolicy::Hold : GapPolicy::Bridge;
  if (auto st = validate(m); !st) cfg.fail(prefix, st.error().message);
}

}  // namespace hrc::collaboration
