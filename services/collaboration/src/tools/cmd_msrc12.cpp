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
  std::vector<double> err, perr;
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
  }
  nlohmann::json pg = nlohmann::json::object();
  for (auto& [k, v] : per_g) pg[k] = to_json(compute_stats(v), 1000.0);
  const auto pct = [&](std::size_t x) { return aps ? 100.0 * static_cast<double>(x) / static_cast<double>(aps) : 0.0; };
  return {{"pairs", rs.size()},
          {"triggers",
           {{"total", aps}, {"detected", matched}, {"detected_pct", pct(matched)}, {"window_s", window_s},
            {"false_detections", fals}, {"false_per_100_action_points", pct(fals)},
            {"error_ms", to_json(compute_stats(err), 1000.0)}, {"per_group_error_ms", pg}}},
          {"progress", {{"error_pct", to_json(compute_stats(perr), 100.0)}}},
          {"update", {{"frames", frames}, {"us_per_frame", frames ? 1e6 * secs / static_cast<double>(frames) : 0.0}}}};
}

std::vector<Msrc12PairResult> run(const std::vector<Pair>& pairs, const Msrc12Protocol& p, bool verbose) {
  std::vector<Msrc12PairResult> out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (auto r = evaluate_msrc12_pair(*pairs[i].first, *pairs[i].second, p)) out.push_back(std::move(*r));
    if (verbose && (i % 20 == 0 || i + 1 == pairs.size())) std::cerr << "\rpairs " << (i + 1) << "/" << pairs.size() << std::flush;
  }
  if (verbose) std::cerr << "\n";
  return out;
}

double score(const nlohmann::json& s) {
  const auto& t = s["triggers"];
  return t["detected_pct"].get<double>() - t["false_per_100_action_points"].get<double>() -
         0.01 * t["error_ms"]["mean"].get<double>();
}

nlohmann::json protocol_json(const Msrc12Protocol& p) {
  return {{"a", p.trigger.a}, {"threshold", p.trigger.threshold == ThresholdMode::Absolute ? "abs" : "rel"},
          {"confirm_s", p.trigger.confirm_s}, {"confirm", p.trigger.confirm == ConfirmMode::LocalMin ? "local_min" : "spring"},
          {"template_fraction", p.template_fraction}, {"author_rep", p.author_rep}, {"window_s", p.window_s},
          {"monotonic_progress", p.progress.monotonic}, {"centre_tau_s", p.centre_tau_s}};
}

}  // namespace

int cmd_eval_msrc12(int argc, char** argv) {
  const std::vector<std::string> vf = {"--report", "--png", "--a", "--confirm", "--threshold", "--fraction", "--rep", "--window", "--max-pairs", "--centre-tau"};
  auto a = parse_args(argc, argv, 2, vf, {"--json", "--help", "--tune", "--spring-confirm", "--no-monotonic"});
  if (!a) { std::cerr << "error: " << a.error().message << "\n"; return kExitUsage; }
  if (a->has("--help") || a->positional.size() != 1) {
    (a->has("--help") ? std::cout : std::cerr)
        << "usage: hrc-collab eval-msrc12 <dir> [--json] [--report out.json] [--png out.png] [--tune]\n"
           "  [--a X] [--threshold rel|abs] [--confirm S] [--spring-confirm] [--fraction F] [--rep K]\n"
           "  [--window S] [--max-pairs N] [--no-monotonic] [--centre-tau S]\n"
           "  --centre-tau S: body-centred features (hands - head, head - EMA(head, S)); 0 = raw\n"
           "Protocol: for each person and gesture with two sequences A, B: author a trigger from\n"
           "repetition K of A (ending at its action point, starting F x the previous action-point\n"
           "interval earlier) and act with all of B; a detection within --window s (default 1) of\n"
           "an action point matches it, others are false detections. Persons are split in two:\n"
           "train (1st, 3rd, ... in sorted order) and test; --tune grid-searches a, F and confirm on\n"
           "train; figures are reported for both splits.\n";
    return a->has("--help") ? kExitOk : kExitUsage;
  }
  Msrc12Protocol proto = msrc12_defaults();
  struct NumFlag { const char* flag; double* dst; double lo, hi; };
  double rep = static_cast<double>(proto.author_rep);
  double max_pairs = 1e9;
  for (auto nf : {NumFlag{"--a", &proto.trigger.a, 1e-6, 100}, NumFlag{"--confirm", &proto.trigger.confirm_s, 0, 2},
                  NumFlag{"--fraction", &proto.template_fraction, 0.05, 1}, NumFlag{"--rep", &rep, 1, 8},
                  NumFlag{"--window", &proto.window_s, 0.05, 5}, NumFlag{"--max-pairs", &max_pairs, 1, 1e9}, NumFlag{"--centre-tau", &proto.centre_tau_s, 0, 600}}) {
    auto v = number_flag(*a, nf.flag, *nf.dst, nf.lo, nf.hi);
    if (!v) { std::cerr << "error: " << v.error().message << "\n"; return kExitUsage; }
    *nf.dst = *v;
  }
  proto.author_rep = static_cast<std::size_t>(rep);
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
  for (const auto& [key, v] : by)
    for (auto* x : v)
      for (auto* y : v)
        if (x != y) (train_persons.count(key.first) ? train : test).emplace_back(x, y);
  const auto cap = static_cast<std::size_t>(max_pairs);
  if (train.size() > cap) train.resize(cap);
  if (test.size() > cap) test.resize(cap);
  nlohmann::json tuning = nlohmann::json::array();
  if (a->has("--tune")) {
    double best = -1e9;
    Msrc12Protocol best_p = proto;
    for (double tau : {0.0, 3.0})
    for (double av : {0.6, 0.8, 1.0, 1.2, 1.5})
      for (double fr : {0.4, 0.6, 0.8})
        for (double cs : {0.1, 0.2, 0.3}) {
          Msrc12Protocol p = proto;
          p.trigger.a = av; p.template_fraction = fr; p.trigger.confirm_s = cs; p.centre_tau_s = tau;
          auto s = summarize_msrc(run(train, p, false), p.window_s);
          const double sc = score(s);
          tuning.push_back({{"a", av}, {"centre_tau_s", tau}, {"fraction", fr}, {"confirm_s", cs}, {"score", sc},
                            {"detected_pct", s["triggers"]["detected_pct"]}, {"false_per_100", s["triggers"]["false_per_100_action_points"]},
                            {"mean_error_ms", s["triggers"]["error_ms"]["mean"]}});
          std::cerr << "tune a=" << av << " f=" << fr << " confirm=" << cs << " score=" << sc << "\n";
          if (sc > best) { best = sc; best_p = p; }
        }
    proto = best_p;
  }
  auto rtrain = run(train, proto, true);
  auto rtest = run(test, proto, true);
  nlohmann::json report{{"command", "eval-msrc12"}, {"dataset", dir.string()}, {"params", protocol_json(proto)},
                        {"split", "persons alternately train/test in sorted order"},
                        {"train", summarize_msrc(rtrain, proto.window_s)}, {"test", summarize_msrc(rtest, proto.window_s)}};
  if (!tuning.empty()) report["tuning"] = tuning;
  std::vector<double> es;
  for (const auto& r : rtest) for (double e : r.errors_s) es.push_back(1000.0 * e);
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  std::ostringstream text;
  text << "eval-msrc12 a=" << proto.trigger.a << " fraction=" << proto.template_fraction << " confirm_s=" << proto.trigger.confirm_s << "\n"
       << "train (" << rtrain.size() << " pairs):\n" << describe(report["train"])
       << "test (" << rtest.size() << " pairs):\n" << describe(report["test"]);
  return finish_report(*a, report, text.str());
}

}  // namespace hrc::collaboration::cli
