/// hrc-collab eval-msrc12: trigger detection and progress on real Kinect data (MSRC-12).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "core/eval_metrics.hpp"
#include "core/msrc12.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"
#include "tools/defaults.hpp"

namespace hrc::collaboration::cli {

namespace {

using Pair = std::pair<const Msrc12Sequence*, const Msrc12Sequence*>;

nlohmann::json summarize_msrc(const std::vector<Msrc12PairResult>& rs, double window_s) {
  std::size_t aps = 0, matched = 0, fals = 0, frames = 0;
  double secs = 0;
  std::vector<double> err, perr, clock;
  std::map<std::string, std::vector<double>> per_g;
  for (const auto& r : rs) {
    aps += r.action_points;
    matched += r.matched;
    fals += r.false_detections;
    frames += r.frames;
    secs += r.update_seconds;
    err.insert(err.end(), r.errors_s.begin(), r.errors_s.end());
    auto& g = per_g["G" + std::to_string(r.gesture)];
    g.insert(g.end(), r.errors_s.begin(), r.errors_s.end());
    perr.insert(perr.end(), r.progress_errors.begin(), r.progress_errors.end());
    clock.insert(clock.end(), r.progress_clock_errors.begin(), r.progress_clock_errors.end());
  }
  nlohmann::json pg = nlohmann::json::object();
  for (auto& [k, v] : per_g) pg[k] = to_json(compute_stats(v), 1000.0);
  const auto pct = [&](std::size_t x) { return aps ? 100.0 * static_cast<double>(x) / static_cast<double>(aps) : 0.0; };
  return {{"pairs", rs.size()},
          {"triggers",
           {{"total", aps}, {"detected", matched}, {"detected_pct", pct(matched)}, {"window_s", window_s},
            {"false_detections", fals}, {"false_per_100_action_points", pct(fals)},
            {"error_ms", to_json(compute_stats(err), 1000.0)}, {"per_group_error_ms", pg}}},
          {"progress", {{"error_pct", to_json(compute_stats(perr), 100.0)},
                        {"clock_reference_error_pct", to_json(compute_stats(clock), 100.0)}}},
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

double score(const nlohmann::json& s) {
  const auto& t = s["triggers"];
  return msrc12_trigger_score(t["total"].get<std::size_t>(), t["detected"].get<std::size_t>(),
                              t["false_detections"].get<std::size_t>(), t["error_ms"]["mean"].get<double>());
}

nlohmann::json a_per_gesture_json(const Msrc12Protocol& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [g, av] : p.a_per_gesture) j["G" + std::to_string(g)] = av;
  return j;
}

nlohmann::json protocol_json(const Msrc12Protocol& p) {
  return {{"a", p.trigger.a}, {"threshold", p.trigger.threshold == ThresholdMode::Absolute ? "abs" : "rel"},
          {"confirm_s", p.trigger.confirm_s}, {"min_duration_ratio", p.trigger.min_duration_ratio}, {"max_speedup", p.trigger.max_speedup}, {"confirm", p.trigger.confirm == ConfirmMode::LocalMin ? "local_min" : "spring"},
          {"template_fraction", p.template_fraction}, {"author_rep", p.author_rep}, {"templates", p.templates}, {"window_s", p.window_s},
          {"monotonic_progress", p.progress.monotonic}, {"progress_exponent", p.progress.sqrt_exponent}, {"progress_smoothing", p.progress.smoothing}, {"centre_tau_s", p.centre_tau_s}, {"a_per_gesture", a_per_gesture_json(p)}};
}

}  // namespace

int cmd_eval_msrc12(int argc, char** argv) {
  const std::vector<std::string> vf = {"--report", "--png", "--a", "--confirm", "--threshold", "--fraction", "--rep", "--window", "--max-pairs", "--centre-tau", "--templates", "--min-duration", "--progress-exp", "--progress-smooth", "--max-speedup"};
  auto a = parse_args(argc, argv, 2, vf, {"--json", "--help", "--tune", "--spring-confirm", "--no-monotonic", "--within", "--per-gesture-a"});
  if (!a) { std::cerr << "error: " << a.error().message << "\n"; return kExitUsage; }
  if (a->has("--help") || a->positional.size() != 1) {
    (a->has("--help") ? std::cout : std::cerr)
        << "usage: hrc-collab eval-msrc12 <dir> [--json] [--report out.json] [--png out.png] [--tune]\n"
           "  [--within] [--templates K] [--per-gesture-a] [--a X] [--threshold rel|abs] [--confirm S]\n"
           "  [--spring-confirm] [--min-duration R] [--max-speedup R] [--fraction F] [--rep K] [--window S] [--max-pairs N]\n"
           "  [--no-monotonic] [--progress-exp E] [--progress-smooth T] [--centre-tau S]\n"
           "  --centre-tau S: body-centred features (hands - head, head - EMA(head, S)); 0 = raw\n"
           "Protocol (cross, default): for each person and gesture with two sequences A, B: author a\n"
           "trigger from repetitions K.. K+templates-1 of A (each ending at its action point, starting F x\n"
           "the previous action-point interval earlier) and act with all of B. --within: author from the\n"
           "first repetitions of a sequence and act with its later ones (the paper's setting). A detection\n"
           "within --window s (default 1) of an action point matches it, others are false detections.\n"
           "Persons are split in two: train (1st, 3rd, ... in sorted order) and test; --tune grid-searches\n"
           "a, confirm, min duration, max speed-up (and with --per-gesture-a one a per gesture) and the progress\n"
           "smoothing on train only; figures are reported for both splits.\n";
    return a->has("--help") ? kExitOk : kExitUsage;
  }
  Msrc12Protocol proto = msrc12_defaults();
  struct NumFlag { const char* flag; double* dst; double lo, hi; };
  double rep = static_cast<double>(proto.author_rep);
  double max_pairs = 1e9;
  double templates = static_cast<double>(proto.templates);
  double speedup = static_cast<double>(proto.trigger.max_speedup);
  for (auto nf : {NumFlag{"--a", &proto.trigger.a, 1e-6, 100}, NumFlag{"--confirm", &proto.trigger.confirm_s, 0, 2},
                  NumFlag{"--fraction", &proto.template_fraction, 0.05, 1}, NumFlag{"--rep", &rep, 1, 8},
                  NumFlag{"--window", &proto.window_s, 0.05, 5}, NumFlag{"--max-pairs", &max_pairs, 1, 1e9}, NumFlag{"--centre-tau", &proto.centre_tau_s, 0, 600},
                  NumFlag{"--templates", &templates, 1, 20}, NumFlag{"--max-speedup", &speedup, 0, 10},
                  NumFlag{"--min-duration", &proto.trigger.min_duration_ratio, 0, 1},
                  NumFlag{"--progress-exp", &proto.progress.sqrt_exponent, 0, 1},
                  NumFlag{"--progress-smooth", &proto.progress.smoothing, 0, 2}}) {
    auto v = number_flag(*a, nf.flag, *nf.dst, nf.lo, nf.hi);
    if (!v) { std::cerr << "error: " << v.error().message << "\n"; return kExitUsage; }
    *nf.dst = *v;
  }
  proto.author_rep = static_cast<std::size_t>(rep);
  proto.templates = static_cast<std::size_t>(templates);
  proto.trigger.max_speedup = static_cast<int>(speedup);
  if (auto th = a->get("--threshold")) {
    if (*th != "rel" && *th != "abs") { std::cerr << "error: option --threshold = '" << *th << "' (allowed: rel, abs)\n"; return kExitUsage; }
    proto.trigger.threshold = *th == "abs" ? ThresholdMode::Absolute : ThresholdMode::RelativeToSpread;
  }
  if (a->has("--spring-confirm")) proto.trigger.confirm = ConfirmMode::Spring;
  if (a->has("--no-monotonic")) proto.progress.monotonic = false;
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
  std::map<std::pair<std::string, int>, std::vector<const Msrc12Sequence*>> by;
  std::set<std::string> persons;
  for (const auto& s : *seqs) { by[{s.person, s.gesture}].push_back(&s); persons.insert(s.person); }
  std::set<std::string> train_persons;
  std::size_t idx = 0;
  for (const auto& p : persons) if (idx++ % 2 == 0) train_persons.insert(p);
  std::vector<Pair> train, test;
  const bool within = a->has("--within");
  for (const auto& [key, v] : by)
    for (auto* x : v)
      for (auto* y : v)
        if (within ? x == y : x != y) (train_persons.count(key.first) ? train : test).emplace_back(x, y);
  const auto cap = static_cast<std::size_t>(max_pairs);
  if (train.size() > cap) train.resize(cap);
  if (test.size() > cap) test.resize(cap);
  nlohmann::json tuning = nlohmann::json::array();
  if (a->has("--tune")) {  // everything below sees the training persons only
    double best = -1e9;
    Msrc12Protocol best_p = proto;
    const std::vector<double> a_grid = {0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2};
    // Slope constraint off (0) or at most 2x / 3x faster than a template; with it on, the
    // min-duration gate may be lower or off (0).
    for (int sp : {0, 2, 3})
    for (double md : sp == 0 ? std::vector<double>{0.4, 0.5, 0.6} : std::vector<double>{0.0, 0.4, 0.6})
      for (double av : a_grid)
        for (double cs : {0.1, 0.15, 0.2, 0.3}) {
          Msrc12Protocol p = proto;
          p.trigger.a = av; p.trigger.confirm_s = cs; p.trigger.min_duration_ratio = md; p.trigger.max_speedup = sp;
          auto s = summarize_msrc(run(train, p, false), p.window_s);
          const double sc = score(s);
          tuning.push_back({{"a", av}, {"min_duration_ratio", md}, {"max_speedup", sp}, {"confirm_s", cs}, {"score", sc},
                            {"detected_pct", s["triggers"]["detected_pct"]}, {"false_per_100", s["triggers"]["false_per_100_action_points"]},
                            {"mean_error_ms", s["triggers"]["error_ms"]["mean"]}});
          std::cerr << "tune a=" << av << " min_duration=" << md << " max_speedup=" << sp << " confirm=" << cs << " score=" << sc << "\n";
          if (sc > best) { best = sc; best_p = p; }
        }
    proto = best_p;
    if (a->has("--per-gesture-a")) {  // per-gesture a at the chosen confirm / min duration
      std::map<double, std::vector<Msrc12PairResult>> by_a;
      for (double av : a_grid) {
        Msrc12Protocol p = proto;
        p.trigger.a = av;
        by_a[av] = run(train, p, false);
      }
      proto.a_per_gesture = choose_per_gesture_a(by_a);
    }
    double best_prog = 1e9;  // progress smoothing: lowest mean error on train
    for (double sm : {0.0, 0.2, 0.4, 0.8, 1.2}) {
      Msrc12Protocol p = proto;
      p.progress.smoothing = sm;
      const double e = summarize_msrc(run(train, p, false), p.window_s)["progress"]["error_pct"]["mean"].get<double>();
      tuning.push_back({{"progress_smoothing", sm}, {"progress_error_mean_pct", e}});
      std::cerr << "tune progress smoothing=" << sm << " error=" << e << "\n";
      if (e < best_prog) { best_prog = e; proto.progress.smoothing = sm; }
    }
  }
  auto rtrain = run(train, proto, true);
  auto rtest = run(test, proto, true);
  nlohmann::json report{{"command", "eval-msrc12"}, {"dataset", dir.string()}, {"params", protocol_json(proto)},
                        {"split", "persons alternately train/test in sorted order"},
                        {"protocol", within ? "within: author from the first repetitions of a sequence, act with its later ones"
                                            : "cross: author from sequence A, act with the other sequence B of that person and gesture"},
                        {"train", summarize_msrc(rtrain, proto.window_s)}, {"test", summarize_msrc(rtest, proto.window_s)}};
  if (!tuning.empty()) report["tuning"] = tuning;
  std::vector<double> es;
  for (const auto& r : rtest) for (double e : r.errors_s) es.push_back(1000.0 * e);
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  nlohmann::json per_pair = nlohmann::json::array();  // held-out pairs, to see where misses come from
  for (const auto& r : rtest)
    per_pair.push_back({{"author", r.author}, {"act", r.act}, {"action_points", r.action_points},
                        {"matched", r.matched}, {"false_detections", r.false_detections},
                        {"detections_s", r.detections}});
  report["test_pairs"] = per_pair;
  std::vector<double> bias(100, 0.0), mae(100, 0.0);  // held-out progress error by actual progress 1..100 %
  std::size_t cycles = 0;
  for (const auto& r : rtest)
    for (std::size_t i = 0; i < r.progress_signed.size(); ++i) {
      bias[i % 100] += r.progress_signed[i];
      mae[i % 100] += r.progress_errors[i];
      if (i % 100 == 0) ++cycles;
    }
  for (int q = 0; q < 100; ++q) {
    bias[q] = cycles ? 100.0 * bias[q] / static_cast<double>(cycles) : 0.0;
    mae[q] = cycles ? 100.0 * mae[q] / static_cast<double>(cycles) : 0.0;
  }
  report["test_progress_by_actual_pct"] = {{"mean_signed_error_pct", bias}, {"mean_abs_error_pct", mae}};
  std::ostringstream text;
  text << "eval-msrc12 a=" << proto.trigger.a << " fraction=" << proto.template_fraction << " confirm_s=" << proto.trigger.confirm_s << "\n"
       << "train (" << rtrain.size() << " pairs):\n" << describe(report["train"])
       << "test (" << rtest.size() << " pairs):\n" << describe(report["test"]);
  return finish_report(*a, report, text.str());
}

}  // namespace hrc::collaboration::cli
