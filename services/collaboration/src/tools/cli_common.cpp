#include "tools/cli_common.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/take_io.hpp"

namespace hrc::collaboration::cli {

const std::vector<std::string> kModelValueFlags = {"--a", "--confirm", "--threshold", "--sync-complete", "--progress-smooth",
                                                   "--velocity", "--max-speedup", "--adapt", "--adapt-confidence", "--expect", "--expect-tolerance",
                                                   "--max-gap", "--max-bridge", "--gap-policy", "--confirm-score", "--plane-max",
                                                   "--spatial-check"};
const std::vector<std::string> kModelSwitchFlags = {"--no-monotonic", "--spring-confirm", "--no-lookahead"};
const char* kModelFlagsHelp =
    "  --a X               trigger threshold coefficient, eps = a*n*spread (default see README), (0, 100]\n"
    "  --threshold M       rel (eps = a*n*spread, default) | abs (paper: eps = a*n, a in m/frame)\n"
    "  --confirm S         seconds without improvement before a trigger fires, [0, 2]\n"
    "  --spring-confirm    use SPRING's report rule instead of the local-minimum rule\n"
    "  --confirm-score R   a candidate with score s < R waits only confirm x s / R (0 = off), [0, 1]\n"
    "  --sync-complete P   progress at which a synchronize group completes, (0, 1]\n"
    "  --no-monotonic      allow the progress estimate to go backwards\n"
    "  --progress-smooth T alpha-beta smoothing of progress, time constant T x group length (0 = off), [0, 2]\n"
    "  --no-lookahead      do not watch the next trigger during synchronize/empty groups\n"
    "  --velocity W        velocity (first-difference) features alongside positions, weight W (0 = off), [0, 10]\n"
    "  --max-speedup R     slope constraint: a match at most R x faster than the group (0 = off), [0, 10]\n"
    "  --plane-max F       out-of-plane gate: reject a match whose 9-D motion lies F further outside the\n"
    "                      group's plane than its authored performances' (0 = off), [0, 1]\n"
    "  --spatial-check F   a group with examples fires only on a match that lies, in all 9 coordinates,\n"
    "                      within F x its performances' own spread of the nearest one (0 = off), [0, 10]\n"
    "  --adapt M           online template adaptation: keep up to M fired matches as extra templates (0 = off), [0, 10]\n"
    "  --adapt-confidence C  adopt a fired match only if its score d / eps <= C, (0, 1]\n"
    "  --expect S          expected-time acceptance: also accept a match with score in [1, S) that ends within\n"
    "                      D x its authored delay of when the authored clip says it should (0 = off), 0 or (1, 10]\n"
    "  --expect-tolerance D  half-width of that window as a fraction of the authored delay, (0, 0.5]\n"
    "  --max-gap S         tracking loss: untracked gaps are bridged (interpolated when tracking returns);\n"
    "                      one longer than S seconds is reported (default 0.5), (0, 10]\n"
    "  --max-bridge S      a gap longer than S seconds is not interpolated (default 5), [max-gap, 60]\n"
    "  --gap-policy P      bridge (default) | hold (repeat the last tracked frame) | raw (pass untracked\n"
    "                      frames to DTW unchanged: the model before tracking-loss handling)\n";

int usage_error(const std::string& msg) {
  std::cerr << "error: " << msg << "\n";
  return kExitUsage;
}

std::vector<std::string> with(std::vector<std::string> flags, const std::vector<std::string>& more) {
  flags.insert(flags.end(), more.begin(), more.end());
  return flags;
}

bool Args::has(const std::string& s) const { return std::find(switches.begin(), switches.end(), s) != switches.end(); }

std::optional<std::string> Args::get(const std::string& k) const {
  auto it = values.find(k);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

Result<Args> parse_args(int argc, char** argv, int first, const std::vector<std::string>& value_flags,
                        const std::vector<std::string>& switch_flags) {
  Args a;
  for (int i = first; i < argc; ++i) {
    const std::string s = argv[i];
    if (std::find(value_flags.begin(), value_flags.end(), s) != value_flags.end()) {
      if (i + 1 >= argc) return make_error(ErrorCode::InvalidArgument, "option " + s + " needs a value");
      a.values[s] = argv[++i];
    } else if (std::find(switch_flags.begin(), switch_flags.end(), s) != switch_flags.end()) {
      a.switches.push_back(s);
    } else if (s.rfind("--", 0) == 0) {
      return make_error(ErrorCode::InvalidArgument, "unknown option " + s + " (see --help)");
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

Result<double> number_flag(const Args& a, const std::string& flag, double def, double lo, double hi) {
  auto v = a.get(flag);
  if (!v) return def;
  char* end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (end == v->c_str() || *end != '\0' || !(x >= lo && x <= hi)) {
    std::ostringstream ss;
    ss << "option " << flag << " = '" << *v << "' must be a number in [" << lo << ", " << hi << "]";
    return make_error(ErrorCode::InvalidArgument, ss.str());
  }
  return x;
}

Result<DropoutConfig> dropout_from(const Args& a) {
  DropoutConfig d;
  d.seed = 0;
  auto f = number_flag(a, "--dropout", d.fraction, 0.0, 0.5);
  if (!f) return f.error();
  auto lo = number_flag(a, "--dropout-min", d.min_s, 1e-3, 10.0);
  if (!lo) return lo.error();
  auto hi = number_flag(a, "--dropout-max", d.max_s, 1e-3, 10.0);
  if (!hi) return hi.error();
  if (*hi < *lo) return make_error(ErrorCode::InvalidArgument, "option --dropout-max must be at least --dropout-min");
  d.fraction = *f;
  d.min_s = *lo;
  d.max_s = *hi;
  return d;
}

std::uint64_t dropout_seed(std::uint64_t seed, std::size_t user, std::size_t take) { return seed * 1000003 + user * 101 + take; }

Result<GapPolicy> gap_policy_from(const Args& a, GapPolicy def, bool allow_raw) {
  const auto gp = a.get("--gap-policy");
  if (!gp) return def;
  if (*gp == "bridge") return GapPolicy::Bridge;
  if (*gp == "hold") return GapPolicy::Hold;
  if (*gp == "raw" && allow_raw) return GapPolicy::Raw;
  return make_error(ErrorCode::InvalidArgument, "option --gap-policy = '" + *gp + "' (allowed: bridge, hold" +
                                                    (allow_raw ? ", raw)" : ")"));
}

Result<ModelConfig> model_config_from(const Args& a, ModelConfig cfg) {
  auto av = number_flag(a, "--a", cfg.trigger.a, 1e-6, 100.0);
  if (!av) return av.error();
  cfg.trigger.a = *av;
  auto cf = number_flag(a, "--confirm", cfg.trigger.confirm_s, 0.0, 2.0);
  if (!cf) return cf.error();
  cfg.trigger.confirm_s = *cf;
  auto sc = number_flag(a, "--sync-complete", cfg.sync_complete, 0.01, 1.0);
  if (!sc) return sc.error();
  cfg.sync_complete = *sc;
  auto ps = number_flag(a, "--progress-smooth", cfg.progress.smoothing, 0.0, 2.0);
  if (!ps) return ps.error();
  cfg.progress.smoothing = *ps;
  auto vw = number_flag(a, "--velocity", cfg.trigger.velocity_weight, 0.0, 10.0);
  if (!vw) return vw.error();
  cfg.trigger.velocity_weight = *vw;
  auto ms = number_flag(a, "--max-speedup", cfg.trigger.max_speedup, 0.0, 10.0);
  if (!ms) return ms.error();
  cfg.trigger.max_speedup = static_cast<int>(*ms);
  auto pm = number_flag(a, "--plane-max", cfg.trigger.plane_max_out, 0.0, 1.0);
  if (!pm) return pm.error();
  cfg.trigger.plane_max_out = *pm;
  auto sc9 = number_flag(a, "--spatial-check", cfg.trigger.spatial_check, 0.0, 10.0);
  if (!sc9) return sc9.error();
  cfg.trigger.spatial_check = *sc9;
  auto am = number_flag(a, "--adapt", cfg.trigger.adapt_max, 0.0, 10.0);
  if (!am) return am.error();
  cfg.trigger.adapt_max = static_cast<int>(*am);
  auto ac = number_flag(a, "--adapt-confidence", cfg.trigger.adapt_confidence, 1e-6, 1.0);
  if (!ac) return ac.error();
  cfg.trigger.adapt_confidence = *ac;
  auto ex = number_flag(a, "--expect", cfg.trigger.expect_max_score, 0.0, 10.0);
  if (!ex) return ex.error();
  if (*ex != 0.0 && !(*ex > 1.0))
    return make_error(ErrorCode::InvalidArgument, "option --expect = '" + *a.get("--expect") + "' must be 0 (off) or in (1, 10]");
  cfg.trigger.expect_max_score = *ex;
  auto et = number_flag(a, "--expect-tolerance", cfg.trigger.expect_tolerance, 1e-6, 0.5);
  if (!et) return et.error();
  cfg.trigger.expect_tolerance = *et;
  auto cs = number_flag(a, "--confirm-score", cfg.trigger.confirm_score_ref, 0.0, 1.0);
  if (!cs) return cs.error();
  cfg.trigger.confirm_score_ref = *cs;
  auto mg = number_flag(a, "--max-gap", cfg.max_gap_s, 1e-3, 10.0);
  if (!mg) return mg.error();
  cfg.max_gap_s = *mg;
  auto mb = number_flag(a, "--max-bridge", cfg.max_bridge_s, 1e-3, 60.0);
  if (!mb) return mb.error();
  cfg.max_bridge_s = *mb;
  if (cfg.max_bridge_s < cfg.max_gap_s) return make_error(ErrorCode::InvalidArgument, "option --max-bridge must be at least --max-gap");
  auto gp = gap_policy_from(a, cfg.gap_policy, true);
  if (!gp) return gp.error();
  cfg.gap_policy = *gp;
  if (auto th = a.get("--threshold")) {
    if (*th == "rel") cfg.trigger.threshold = ThresholdMode::RelativeToSpread;
    else if (*th == "abs") cfg.trigger.threshold = ThresholdMode::Absolute;
    else return make_error(ErrorCode::InvalidArgument, "option --threshold = '" + *th + "' (allowed: rel, abs)");
  }
  if (a.has("--spring-confirm")) cfg.trigger.confirm = ConfirmMode::Spring;
  if (a.has("--no-monotonic")) cfg.progress.monotonic = false;
  if (a.has("--no-lookahead")) cfg.lookahead_trigger = false;
  return cfg;
}

nlohmann::json to_json(const ModelConfig& c) {
  return {{"a", c.trigger.a},
          {"threshold", c.trigger.threshold == ThresholdMode::Absolute ? "abs" : "rel"},
          {"confirm", c.trigger.confirm == ConfirmMode::LocalMin ? "local_min" : "spring"},
          {"confirm_s", c.trigger.confirm_s}, {"confirm_score_ref", c.trigger.confirm_score_ref},
          {"min_duration_ratio", c.trigger.min_duration_ratio},
          {"max_duration_ratio", c.trigger.max_duration_ratio},
          {"max_speedup", c.trigger.max_speedup}, {"plane_max_out", c.trigger.plane_max_out}, {"spatial_check", c.trigger.spatial_check}, {"velocity_weight", c.trigger.velocity_weight},
          {"adapt_max", c.trigger.adapt_max}, {"adapt_confidence", c.trigger.adapt_confidence},
          {"expect_max_score", c.trigger.expect_max_score}, {"expect_tolerance", c.trigger.expect_tolerance},
          {"sync_complete", c.sync_complete},
          {"monotonic_progress", c.progress.monotonic}, {"progress_smoothing", c.progress.smoothing},
          {"lookahead_trigger", c.lookahead_trigger}, {"max_gap_s", c.max_gap_s}, {"max_bridge_s", c.max_bridge_s},
          {"gap_policy", c.gap_policy == GapPolicy::Bridge ? "bridge" : c.gap_policy == GapPolicy::Hold ? "hold" : "raw"}};
}

namespace {

bool python_has_matplotlib(const std::string& py) {
  const std::string cmd = py + " -c \"import matplotlib\" >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

void write_png(const std::string& report, const std::string& png) {
  const std::string script = std::string(HRC_SOURCE_DIR) + "/tools/plot/collab_eval.py";
  std::string py;
  for (const char* cand : {"python3", "/usr/bin/python3"})
    if (python_has_matplotlib(cand)) { py = cand; break; }
  if (py.empty()) {
    std::cerr << "warning: python3 with matplotlib not found; wrote only the JSON report " << report << "\n";
    return;
  }
  const std::string cmd = py + " '" + script + "' '" + report + "' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) std::cerr << "warning: plotting failed (" << cmd << "); JSON report kept\n";
}

}  // namespace

int finish_report(const Args& a, const nlohmann::json& report, const std::string& text) {
  std::string report_path = a.get("--report").value_or("");
  const auto png = a.get("--png");
  if (png && report_path.empty()) report_path = std::filesystem::path(*png).replace_extension(".json").string();
  if (!report_path.empty()) {
    if (auto st = write_text_file(report_path, report.dump(1)); !st) {
      std::cerr << "error: " << st.error().message << "\n";
      return kExitFail;
    }
  }
  if (png) write_png(report_path, *png);
  nlohmann::json brief = report;
  brief.erase("samples");
  if (a.has("--json")) std::cout << brief.dump(1) << "\n";
  else std::cout << text;
  return kExitOk;
}

std::string describe(const nlohmann::json& b) {
  std::ostringstream ss;
  ss.setf(std::ios::fixed);
  ss.precision(2);
  const auto& t = b["triggers"];
  ss << "  triggers detected " << t["detected"] << "/" << t["total"] << " (" << t["detected_pct"].get<double>() << " %)"
     << ", false detections " << t["false_detections"] << "\n"
     << "  detection error ms: mean " << t["error_ms"]["mean"].get<double>() << " sd " << t["error_ms"]["sd"].get<double>()
     << " q80 " << t["error_ms"]["q80"].get<double>() << "\n";
  if (b.contains("progress"))
    ss << "  progress error %: mean " << b["progress"]["error_pct"]["mean"].get<double>() << " sd "
       << b["progress"]["error_pct"]["sd"].get<double>() << " q80 " << b["progress"]["error_pct"]["q80"].get<double>() << "\n";
  if (b.contains("update")) ss << "  update us/frame: " << b["update"]["us_per_frame"].get<double>() << "\n";
  return ss.str();
}

}  // namespace hrc::collaboration::cli
