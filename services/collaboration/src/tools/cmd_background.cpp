/// hrc-collab eval-background: how often each Trigger group of a task would fire on the cell's
/// ordinary motion, a recording that holds none of its gestures (core/background_eval.hpp).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/background_eval.hpp"
#include "core/store/sql_connection.hpp"
#include "core/take_authoring.hpp"
#include "core/task_store.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"
#include "tools/defaults.hpp"

namespace hrc::collaboration::cli {

namespace {

constexpr const char* kUsage =
    "usage: hrc-collab eval-background --background B.csv\n"
    "                                  (--task NAME [--database LOC] [--robot R] | --author A.csv --author-labels A.json)\n"
    "                                  [--json] [--report out.json] [model options]\n"
    "How often each Trigger group of a task would fire on motion that holds none of its gestures: the\n"
    "spurious robot starts per minute. Record the cell's ordinary work without the gestures (hrc collab\n"
    "record); each Trigger group is then awaited over the whole recording, and again after each firing.\n"
    "  --background B.csv  the recording (take CSV: t,head_x,...,right_z; no labels needed)\n"
    "  --task NAME         a stored task, with its examples and its own max_speedup\n"
    "  --database LOC      its store: an SQLite file or a PostgreSQL URI (default: the service's own)\n"
    "  --robot R           the task's robot whose groups are measured (may be left out if it has one)\n"
    "  --author A.csv --author-labels A.json   or a task authored from a labelled take\n"
    "Per group: the firings (times, and the lowest score of each), firings per minute, the lowest score\n"
    "over the recording and when, and the dips below 1.2 that did not fire. A group that fires here\n"
    "needs more examples, a stricter --a, or a more distinct gesture. The model options default to the\n"
    "service's (config/default.yaml, model.*); give the values your service runs with.\n";

/// The task: stored (--task) or authored from a labelled take (--author).
Result<AuthoredTask> task_from(const Args& a) {
  if (a.get("--task").has_value() == a.get("--author").has_value())
    return make_error(ErrorCode::InvalidArgument, "give either --task NAME or --author A.csv --author-labels A.json");
  if (a.get("--author")) {
    if (!a.get("--author-labels")) return make_error(ErrorCode::InvalidArgument, "--author needs --author-labels A.json");
    auto take = read_take(*a.get("--author"), *a.get("--author-labels"));
    if (!take) return take.error();
    return task_from_take(*take, take->name, {a.get("--robot").value_or("robot")});
  }
  const std::string location = a.get("--database").value_or(default_task_store_location());
  std::error_code ec;
  if (!store::is_postgres_uri(location) && !std::filesystem::exists(location, ec))
    return make_error(ErrorCode::NotFound, "no task store at " + location + " (--database LOC)");
  auto store = TaskStore::open(location, "hrc/collaboration");
  if (!store) return store.error();
  auto task = store->load(*a.get("--task"));
  if (!task) return make_error(task.error().code, location + ": " + task.error().message);
  return task;
}

std::string text_of(const BackgroundEval& r, const std::string& file, const std::string& task) {
  std::ostringstream ss;
  ss.setf(std::ios::fixed);
  ss.precision(2);
  ss << "background " << file << ": " << r.minutes << " min (" << r.frames << " frames, " << r.untracked
     << " untracked), task '" << task << "', robot " << r.robot << "\n";
  for (const auto& g : r.groups) {
    ss << "  " << g.name << " (group " << g.group << "): fired " << g.firings.size()
       << (g.firings.size() == 1 ? " time (" : " times (")
       << g.per_minute(r.minutes) << " per min)";
    for (std::size_t k = 0; k < g.firings.size() && k < 5; ++k)
      ss << (k ? ", " : " at ") << g.firings[k] << " s (" << g.firing_scores[k] << ")";
    if (g.firings.size() > 5) ss << ", ...";
    ss << "; lowest score " << g.lowest_score << " at " << g.lowest_at << " s; " << g.near_misses
       << " dips below 1.2 that did not fire\n";
  }
  ss << "  all " << r.groups.size() << " trigger groups: " << r.firings() << " firings ("
     << (r.minutes > 0 ? r.firings() / r.minutes : 0.0) << " per min)\n";
  return ss.str();
}

nlohmann::json json_of(const BackgroundEval& r) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& g : r.groups)
    groups.push_back({{"name", g.name}, {"group", g.group}, {"firings_s", g.firings}, {"firing_scores", g.firing_scores},
                      {"per_minute", g.per_minute(r.minutes)},
                      {"lowest_score", std::isfinite(g.lowest_score) ? nlohmann::json(g.lowest_score) : nlohmann::json()},
                      {"lowest_at_s", g.lowest_at}, {"dips_below_1_2_not_fired", g.near_misses}});
  return {{"robot", r.robot},
          {"minutes", r.minutes},
          {"frames", r.frames},
          {"untracked", r.untracked},
          {"firings", r.firings()},
          {"firings_per_minute", r.minutes > 0 ? r.firings() / r.minutes : 0.0},
          {"groups", groups}};
}

}  // namespace

int cmd_eval_background(int argc, char** argv) {
  auto a = parse_args(argc, argv, 2,
                      with({"--background", "--task", "--database", "--robot", "--author", "--author-labels", "--report"},
                           kModelValueFlags),
                      with({"--json", "--help"}, kModelSwitchFlags));
  if (!a) return usage_error(a.error().message);
  if (a->has("--help")) {
    std::cout << kUsage << kModelFlagsHelp << "Exit codes: 0 ok, 2 bad input or usage, 1 other failure.\n";
    return kExitOk;
  }
  if (!a->positional.empty()) return usage_error("unexpected argument '" + a->positional[0] + "' (see --help)");
  if (!a->get("--background")) return usage_error("missing --background B.csv (see --help)");
  auto cfg = model_config_from(*a, generated_defaults());
  if (!cfg) return usage_error(cfg.error().message);
  auto task = task_from(*a);
  if (!task) return usage_error(task.error().message);
  if (!a->get("--robot") && task->robots.size() != 1)
    return usage_error("task '" + task->name + "' has " + std::to_string(task->robots.size()) + " robots: say which with --robot");
  const std::string robot = a->get("--robot").value_or(task->robots.empty() ? "" : task->robots[0].robot());
  auto stream = read_take_csv(*a->get("--background"));
  if (!stream) return usage_error(stream.error().message);
  auto r = evaluate_background(*task, robot, *stream, *cfg);
  if (!r) return usage_error(*a->get("--background") + ": " + r.error().message);
  nlohmann::json report = json_of(*r);
  report["command"] = "eval-background";
  report["task"] = task->name;
  report["background"] = *a->get("--background");
  report["params"] = to_json(*cfg);
  return finish_report(*a, report, text_of(*r, *a->get("--background"), task->name));
}

}  // namespace hrc::collaboration::cli
