/// hrc-collab eval / generate / eval-generated.
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "core/eval_metrics.hpp"
#include "core/take_generator.hpp"
#include "core/tracking_dropouts.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"
#include "tools/defaults.hpp"

namespace hrc::collaboration::cli {

namespace {

nlohmann::json samples(const std::vector<PairEval>& pairs) {
  std::vector<double> err, perr;
  for (const auto& p : pairs) {
    for (const auto& t : p.triggers)
      if (t.detected) err.push_back(1000.0 * (*t.detected - t.labelled_end));
    for (const auto& g : p.progress)
      for (std::size_t k = 0; k < g.errors.size(); k += 4) perr.push_back(100.0 * g.errors[k]);
  }
  return {{"trigger_signed_error_ms", err}, {"progress_error_pct_every_4th", perr}};
}

/// Tracking loss injected into the acted takes (--dropout): its settings and what it did.
struct Dropouts {
  DropoutConfig cfg;
  std::size_t frames{0}, lost{0};
  std::size_t trigger_ends{0}, trigger_ends_lost{0};  // labelled trigger ends, those on a lost frame
};

/// Marks bursts of the acted take as untracked (seeded per user and take) and counts them.
Result<Take> with_dropouts(const Take& act, std::size_t user, std::size_t take, Dropouts& d) {
  Take out = act;
  DropoutConfig c = d.cfg;
  c.seed = dropout_seed(d.cfg.seed, user, take);
  auto lost = inject_dropouts(out.clip, c);
  if (!lost) return lost.error();
  d.frames += out.clip.size();
  d.lost += *lost;
  for (const auto& g : out.labels.groups)
    if (g.type == GroupType::Trigger) {
      ++d.trigger_ends;
      d.trigger_ends_lost += !is_tracked(out.clip.frames[out.clip.index_at(g.end)]);
    }
  return out;
}

/// All ordered pairs (i != j) of the takes of each user; with examples > 0, every trigger group
/// also gets that many examples from the user's other takes (neither i nor j, in take order).
Result<std::vector<PairEval>> evaluate_users(const std::vector<std::vector<Take>>& users, const ModelConfig& cfg,
                                             std::size_t examples = 0, Dropouts* dropouts = nullptr) {
  std::vector<PairEval> out;
  for (std::size_t u = 0; u < users.size(); ++u) {
    for (std::size_t i = 0; i < users[u].size(); ++i)
      for (std::size_t j = 0; j < users[u].size(); ++j) {
        if (i == j) continue;
        std::vector<const Take*> ex;
        for (std::size_t k = 0; k < users[u].size() && ex.size() < examples; ++k)
          if (k != i && k != j) ex.push_back(&users[u][k]);
        std::optional<Take> lossy;
        if (dropouts && dropouts->cfg.fraction > 0.0) {
          auto t = with_dropouts(users[u][j], u, j, *dropouts);
          if (!t) return t.error();
          lossy = std::move(*t);
        }
        auto r = evaluate_pair(users[u][i], lossy ? *lossy : users[u][j], cfg, ex);
        if (!r) return r.error();
        out.push_back(std::move(*r));
      }
    std::cerr << "\revaluated user " << (u + 1) << "/" << users.size() << std::flush;
  }
  std::cerr << "\n";
  return out;
}

Result<GeneratorConfig> generator_from(const Args& a) {
  GeneratorConfig g;
  auto users = number_flag(a, "--users", 12, 1, 1000);
  if (!users) return users.error();
  auto seed = number_flag(a, "--seed", 1, 0, 1e15);
  if (!seed) return seed.error();
  auto takes = number_flag(a, "--takes", 4, 2, 20);
  if (!takes) return takes.error();
  g.users = static_cast<std::size_t>(*users);
  g.seed = static_cast<std::uint64_t>(*seed);
  g.takes_per_user = static_cast<std::size_t>(*takes);
  return g;
}

}  // namespace

int cmd_eval(int argc, char** argv) {
  const std::vector<std::string> vf = with({"--author", "--author-labels", "--act", "--act-labels", "--example",
                                            "--example-labels", "--report", "--png"}, kModelValueFlags);
  const std::vector<std::string> sf = with({"--json", "--help"}, kModelSwitchFlags);
  auto a = parse_args(argc, argv, 2, vf, sf);
  if (!a) return usage_error(a.error().message);
  if (a->has("--help")) {
    std::cout << "usage: hrc-collab eval --author A.csv --author-labels A.json --act B.csv --act-labels B.json\n"
                 "                       [--example C.csv --example-labels C.json]\n"
                 "                       [--json] [--report out.json] [--png out.png] [model options]\n"
                 "Authors the task from take A (its labelled groups) and acts with take B.\n"
                 "--example: a further performance of the task; its labelled trigger groups become examples\n"
                 "  of A's trigger groups of the same name (one more detector template each).\n"
                 "CSV header: t,head_x,head_y,head_z,left_x,left_y,left_z,right_x,right_y,right_z (s, m)\n"
                 "Labels: {\"groups\":[{\"name\":\"wave\",\"type\":\"trigger\",\"start\":1.2,\"end\":2.9}, ...]}\n"
              << kModelFlagsHelp << "Exit codes: 0 ok, 2 bad input or usage, 1 other failure.\n";
    return kExitOk;
  }
  for (const char* req : {"--author", "--author-labels", "--act", "--act-labels"})
    if (!a->get(req)) return usage_error(std::string("missing ") + req + " (see --help)");
  auto cfg = model_config_from(*a, generated_defaults());
  if (!cfg) return usage_error(cfg.error().message);
  auto author = read_take(*a->get("--author"), *a->get("--author-labels"));
  if (!author) return usage_error(author.error().message);
  auto act = read_take(*a->get("--act"), *a->get("--act-labels"));
  if (!act) return usage_error(act.error().message);
  if (a->get("--example").has_value() != a->get("--example-labels").has_value())
    return usage_error("--example and --example-labels go together (see --help)");
  std::optional<Take> example;
  if (a->get("--example")) {
    auto ex = read_take(*a->get("--example"), *a->get("--example-labels"));
    if (!ex) return usage_error(ex.error().message);
    example = std::move(*ex);
  }
  auto r = evaluate_pair(*author, *act, *cfg, example ? std::vector<const Take*>{&*example} : std::vector<const Take*>{});
  if (!r) return usage_error(r.error().message);
  std::vector<PairEval> pairs{*r};
  nlohmann::json report = summarize(pairs);
  report["command"] = "eval";
  report["params"] = to_json(*cfg);
  nlohmann::json per = nlohmann::json::array();
  for (const auto& t : r->triggers)
    per.push_back({{"group", t.group}, {"labelled_end", t.labelled_end},
                   {"detected", t.detected ? nlohmann::json(*t.detected) : nlohmann::json(nullptr)}});
  report["trigger_list"] = per;
  report["samples"] = samples(pairs);
  return finish_report(*a, report, "eval " + author->name + " -> " + act->name + "\n" + describe(report));
}

int cmd_generate(int argc, char** argv) {
  auto a = parse_args(argc, argv, 2, {"--out", "--users", "--seed", "--takes", "--dropout"}, {"--help"});
  if (!a) return usage_error(a.error().message);
  if (a->has("--help")) {
    std::cout << "usage: hrc-collab generate --out DIR [--users N=12] [--seed S=1] [--takes K=4] [--dropout F=0]\n"
                 "Writes DIR/uNN_tK.csv and .json: six trigger gestures G1-G6 and synchronize S1, S2\n"
                 "(GhostAR Session 1 protocol) with speed changes, pauses, amplitude changes, noise.\n"
                 "--dropout F: the tracker loses the user for about F of each take ([0, 0.5], 0.1-1 s bursts);\n"
                 "  an untracked frame is a row with its time and nine empty cells.\n";
    return kExitOk;
  }
  if (!a->get("--out")) return usage_error("missing --out DIR");
  auto g = generator_from(*a);
  if (!g) return usage_error(g.error().message);
  auto dropout = dropout_from(*a);  // bursts of 0.1-1 s
  if (!dropout) return usage_error(dropout.error().message);
  auto users = generate_takes(*g);
  if (!users) return usage_error(users.error().message);
  std::size_t n = 0;
  for (std::size_t u = 0; u < users->size(); ++u)
    for (std::size_t k = 0; k < (*users)[u].size(); ++k) {
      auto& t = (*users)[u][k];
      DropoutConfig d = *dropout;
      d.seed = dropout_seed(g->seed, u, k);
      if (auto lost = inject_dropouts(t.clip, d); !lost)
        return usage_error(lost.error().message);
      if (auto st = write_take(t, *a->get("--out")); !st) {
        std::cerr << "error: " << st.error().message << "\n";
        return kExitFail;
      }
      ++n;
    }
  std::cout << "wrote " << n << " takes to " << *a->get("--out") << "\n";
  return kExitOk;
}

int cmd_eval_generated(int argc, char** argv) {
  const std::vector<std::string> vf = with({"--users", "--seed", "--takes", "--examples", "--report", "--png",
                                            "--dropout", "--dropout-min", "--dropout-max"}, kModelValueFlags);
  const std::vector<std::string> sf = with({"--json", "--help", "--tune"}, kModelSwitchFlags);
  auto a = parse_args(argc, argv, 2, vf, sf);
  if (!a) return usage_error(a.error().message);
  if (a->has("--help")) {
    std::cout << "usage: hrc-collab eval-generated [--users N=12] [--seed S=1] [--takes K=4] [--examples E=0] [--tune]\n"
                 "                                 [--dropout F [--dropout-min S=0.1] [--dropout-max S=1]]\n"
                 "                                 [--json] [--report out.json] [--png out.png] [model options]\n"
                 "Generates takes and evaluates every ordered (author, act) pair of each user.\n"
                 "--dropout F: the tracker loses the user for about F of each acted take (bursts of\n"
                 "  untracked frames, --dropout-min..--dropout-max s long), [0, 0.5]; see --max-gap, --gap-policy.\n"
                 "--examples E: each trigger group also gets E examples, the same gesture in the user's other\n"
                 "  takes (neither the author nor the acted one), so E <= K - 2.\n"
                 "--tune: grid-search a and confirm on 6 users of seed S+1000 (train), report on seed S.\n"
              << kModelFlagsHelp;
    return kExitOk;
  }
  auto g = generator_from(*a);
  if (!g) return usage_error(g.error().message);
  auto cfg = model_config_from(*a, generated_defaults());
  if (!cfg) return usage_error(cfg.error().message);
  auto examples = number_flag(*a, "--examples", 0, 0, static_cast<double>(g->takes_per_user - 2));
  if (!examples) return usage_error(examples.error().message);
  if (*examples != std::floor(*examples)) return usage_error("option --examples must be a whole number");
  const auto n_examples = static_cast<std::size_t>(*examples);
  Dropouts drop;
  auto dc = dropout_from(*a);
  if (!dc) return usage_error(dc.error().message);
  drop.cfg = *dc;
  drop.cfg.seed = g->seed;
  nlohmann::json tuning = nlohmann::json::array();
  if (a->has("--tune")) {
    GeneratorConfig tg = *g;
    tg.seed = g->seed + 1000;
    tg.users = 6;
    auto train = generate_takes(tg);
    if (!train) return usage_error(train.error().message);
    double best = -1e9;
    ModelConfig best_cfg = *cfg;
    for (double av : {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2})
      for (double cs : {0.0, 0.05, 0.1, 0.2}) {
        ModelConfig c = *cfg;
        c.trigger.a = av;
        c.trigger.confirm_s = cs;
        auto r = evaluate_users(*train, c, n_examples);
        if (!r) return usage_error(r.error().message);
        auto s = summarize(*r);
        const double score = s["triggers"]["within_window_pct"].get<double>() - 0.01 * s["triggers"]["error_ms"]["mean"].get<double>() -
                             0.2 * s["progress"]["error_pct"]["mean"].get<double>();
        tuning.push_back({{"a", av}, {"confirm_s", cs}, {"score", score}, {"train", s}});
        std::cerr << "tune a=" << av << " confirm=" << cs << " score=" << score << "\n";
        if (score > best) { best = score; best_cfg = c; }
      }
    *cfg = best_cfg;
  }
  auto users = generate_takes(*g);
  if (!users) return usage_error(users.error().message);
  auto pairs = evaluate_users(*users, *cfg, n_examples, &drop);
  if (!pairs) return usage_error(pairs.error().message);
  nlohmann::json report = summarize(*pairs);
  report["command"] = "eval-generated";
  if (drop.cfg.fraction > 0.0)
    report["dropout"] = {{"fraction", drop.cfg.fraction}, {"min_s", drop.cfg.min_s}, {"max_s", drop.cfg.max_s},
                         {"lost_frames_pct", 100.0 * static_cast<double>(drop.lost) / static_cast<double>(std::max<std::size_t>(drop.frames, 1))},
                         {"trigger_ends", drop.trigger_ends}, {"trigger_ends_untracked", drop.trigger_ends_lost}};
  report["users"] = g->users;
  report["seed"] = g->seed;
  report["examples"] = n_examples;
  report["params"] = to_json(*cfg);
  if (!tuning.empty()) report["tuning"] = tuning;
  report["samples"] = samples(*pairs);
  std::ostringstream text;
  text << "eval-generated users=" << g->users << " seed=" << g->seed << " a=" << cfg->trigger.a
       << " confirm_s=" << cfg->trigger.confirm_s << "\n";
  if (report.contains("dropout"))
    text << "dropouts: " << report["dropout"]["lost_frames_pct"].get<double>() << " % of acted frames untracked, "
         << drop.trigger_ends_lost << " of " << drop.trigger_ends << " trigger ends untracked\n";
  text << describe(report);
  return finish_report(*a, report, text.str());
}

}  // namespace hrc::collaboration::cli
