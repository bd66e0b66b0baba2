/// hrc-collab tasks: the authored tasks in a task store (SQLite file or PostgreSQL URI), as a
/// user maintains them: list, show, export, import, copy between stores, remove.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "core/store/instance_lock.hpp"
#include "core/store/sql_connection.hpp"
#include "core/take_authoring.hpp"
#include "core/task_json.hpp"
#include "core/task_store.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"

namespace hrc::collaboration::cli {

namespace {

constexpr const char* kTasksUsage =
    "usage: hrc-collab tasks <action> [--database LOC] ...\n"
    "The authored tasks of the collaboration service, in its task store.\n"
    "actions:\n"
    "  list                     name, robots, groups and the current group of each robot\n"
    "  show NAME                the groups of each robot (type, time span, the step_index that authoring\n"
    "                           commands take, examples, robot action)\n"
    "                           and where every instance acting it is, and whether it runs\n"
    "  export NAME [--out F]    the task as JSON (standard output without --out)\n"
    "  export NAME --take A.csv --labels A.json [--robot R]\n"
    "                           the task's recorded clip and robot R's groups as a labelled take\n"
    "                           (the format of 'hrc collab eval' and 'tasks author'; R may be left\n"
    "                           out when the task has one robot); examples and robot actions stay\n"
    "                           in the task JSON\n"
    "  import FILE [--replace]  store the task in FILE (a task JSON, e.g. from export); a task of\n"
    "                           that name is kept unless --replace\n"
    "  author NAME --take A.csv --labels A.json [--robots R1,R2] [--replace]\n"
    "                           author task NAME from a labelled recording (the take format of\n"
    "                           'hrc collab eval'): each robot (default: robot) gets the take's\n"
    "                           groups; robot actions are assigned later (authoring command assign)\n"
    "  copy --to LOC [NAME...]  copy tasks (all without NAME), their progress and the service's\n"
    "                           state (which task was active) to another store, e.g. from SQLite\n"
    "                           to PostgreSQL; existing tasks there are kept unless --replace\n"
    "  remove NAME              delete the task and its progress\n"
    "A task that a running service acts is not removed or replaced, and the state of an instance\n"
    "that runs is not overwritten by copy: stop that service first.\n"
    "options:\n"
    "  --database LOC  the store: an SQLite file or a PostgreSQL URI (postgresql://...); default\n"
    "                  the service's own, $XDG_STATE_HOME/hrc/collaboration.db or\n"
    "                  ~/.local/state/hrc/collaboration.db\n"
    "  --instance S    whose acting position and state are shown and copied, in a store several\n"
    "                  services share (the service's collaboration.instance); default\n"
    "                  hrc/collaboration (namespace hrc, service collaboration)\n"
    "exit codes: 0 done, 1 the store failed, 2 bad input (nothing was changed)\n";

/// The service's scope in the default namespace ("<namespace>/<service name>").
constexpr const char* kDefaultInstance = "hrc/collaboration";

int fail(const std::string& msg, int code) {
  std::cerr << "error: " << msg << "\n";
  return code;
}

int store_error(const Error& e) { return fail(e.message, e.code == ErrorCode::Io ? kExitFail : kExitUsage); }

/// Opens a store; an SQLite file's directory is created first (as the service does).
Result<TaskStore> open_store(const std::string& location, const std::string& scope) {
  if (!store::is_postgres_uri(location)) {
    const std::filesystem::path file(location);
    std::error_code ec;
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  }
  return TaskStore::open(location, scope);
}

/// By name only, so that a task whose JSON no longer parses is still found (and can be replaced or removed).
Result<bool> has_task(const TaskStore& store, const std::string& name) {
  auto names = store.list();
  if (!names) return names.error();
  return std::find(names->begin(), names->end(), name) != names->end();
}

/// A running service acting `task` (the lock of its instance is held and its state says so):
/// removing or replacing the task under it would leave it acting something no longer stored.
/// Returns the refusal, or "" when no running service acts the task.
Result<std::string> acted_by_running_service(const std::string& location, const TaskStore& store, const std::string& task) {
  auto acting = store.positions(task);
  if (!acting) return acting.error();
  std::vector<std::string> scopes;
  for (const auto& p : *acting)
    if (std::find(scopes.begin(), scopes.end(), p.scope) == scopes.end()) scopes.push_back(p.scope);
  for (const auto& scope : scopes) {
    auto holder = store::InstanceLock::holder_of(location, scope);
    if (!holder) return holder.error();
    if (!*holder) continue;
    auto theirs = TaskStore::open(location, scope);
    if (!theirs) return theirs.error();
    const auto active = theirs->meta("active_task");
    const auto mode = theirs->meta("active_mode");
    if (active && *active == task && mode && *mode == "action")
      return "task '" + task + "' is being acted by instance '" + scope + "' (" + **holder +
             "); stop it first (hrc collab cmd stop)";
  }
  return std::string();
}

std::string current_groups(const AuthoredTask& t) {
  std::string out;
  for (std::size_t r = 0; r < t.robots.size(); ++r) {
    if (r) out += ", ";
    out += t.robots[r].robot() + " " + std::to_string(r < t.current_group.size() ? t.current_group[r] : 0) + "/" +
           std::to_string(t.robots[r].full_sequence(t.clip.size()).size());
  }
  return out;
}

int list(TaskStore& store) {
  auto names = store.list();
  if (!names) return store_error(names.error());
  if (names->empty()) {
    std::cout << "no tasks in " << store.location() << "\n";
    return kExitOk;
  }
  std::cout << names->size() << " task" << (names->size() == 1 ? "" : "s") << " in " << store.location() << "\n";
  for (const auto& n : *names) {
    auto t = store.load(n);
    if (!t) {
      std::cout << "  " << n << ": cannot be read: " << t.error().message << "\n";
      continue;
    }
    std::cout << "  " << n << ": " << std::fixed << std::setprecision(1) << t->clip.duration() << " s clip, "
              << t->robots.size() << " robot" << (t->robots.size() == 1 ? "" : "s") << ", current group "
              << current_groups(*t) << "\n";
  }
  return kExitOk;
}

int show(TaskStore& store, const std::string& location, const std::string& name) {
  auto t = store.load(name);
  if (!t) return store_error(t.error());
  std::cout << "task '" << t->name << "': clip of " << t->clip.size() << " frames at " << t->clip.rate_hz << " Hz ("
            << std::fixed << std::setprecision(2) << t->clip.duration() << " s)\n";
  const double hz = t->clip.rate_hz;
  if (auto acting = store.positions(name); acting && !acting->empty()) {
    std::cout << "acting positions (instance: robot group, progress there):\n";
    std::map<std::string, std::string> running_of;  // per scope: one look at its lock
    for (const auto& p : *acting) {
      auto [it, fresh] = running_of.try_emplace(p.scope);
      if (fresh) {
        const auto holder = store::InstanceLock::holder_of(location, p.scope);
        it->second = !holder ? "running unknown: " + holder.error().message
                     : *holder ? "running: " + **holder
                               : "not running";
      }
      const std::string& running = it->second;
      std::cout << "  " << p.scope << (p.scope == store.scope() ? " (this one)" : "") << ": " << p.position.robot << " "
                << p.position.group << ", " << std::setprecision(2) << p.position.progress << " (" << running << ")\n";
    }
  } else if (!acting) {
    return store_error(acting.error());
  }
  for (std::size_t r = 0; r < t->robots.size(); ++r) {
    const auto& seq = t->robots[r];
    const auto full = seq.full_sequence(t->clip.size());
    const std::size_t cur = r < t->current_group.size() ? t->current_group[r] : 0;
    std::cout << "robot '" << seq.robot() << "' (" << full.size() << " groups, current " << cur;
    if (cur < full.size() && r < t->current_progress.size() && t->current_progress[r] > 0.0)
      std::cout << " at progress " << std::setprecision(2) << t->current_progress[r];
    std::cout << ")\n";
    for (std::size_t k = 0; k < full.size(); ++k) {
      const auto& g = full[k];
      std::cout << "  " << (k == cur ? "> " : "  ") << std::setw(2) << k << " " << std::left << std::setw(12)
                << to_string(g.type) << std::setw(14) << (g.name.empty() ? "-" : g.name) << std::right
                << std::setprecision(2) << g.begin / hz << "-" << g.end / hz << " s";
      const long u = seq.user_index(g);
      if (u >= 0) std::cout << ", step_index " << u;  // what authoring commands call the group
      if (!g.examples.empty()) std::cout << ", " << g.examples.size() << " more example(s)";
      if (const auto act = u < 0 ? seq.actions().end() : seq.actions().find(static_cast<std::size_t>(u));
          act != seq.actions().end())
        std::cout << ", robot action " << (act->second.command.empty() ? "(unnamed)" : "'" + act->second.command + "'")
                  << " of " << act->second.duration() << " s";
      std::cout << "\n";
    }
  }
  return kExitOk;
}

/// Writes `text` to `file` through `file.part`: never a half-written file under the real name.
int write_whole_file(const std::string& file, const std::string& text) {
  const std::string tmp = file + ".part";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) return fail("cannot write " + tmp, kExitFail);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) return fail("cannot write " + file + ": " + ec.message(), kExitFail);
  return kExitOk;
}

std::string robot_names(const AuthoredTask& t) {
  std::string out;
  for (const auto& r : t.robots) out += (out.empty() ? "" : ", ") + r.robot();
  return out;
}

/// tasks export NAME --take A.csv --labels A.json [--robot R]: the labelled take of one robot.
int export_take(const AuthoredTask& t, const Args& a) {
  const auto take = a.get("--take"), labels = a.get("--labels");
  if (!take || !labels) return fail("tasks export needs both --take A.csv and --labels A.json", kExitUsage);
  if (a.get("--out")) return fail("tasks export takes --out (task JSON) or --take/--labels (a take), not both", kExitUsage);
  if (a.get("--robots")) return fail("tasks export writes the groups of one robot: --robot R, not --robots", kExitUsage);
  if (!a.get("--robot") && t.robots.size() != 1)
    return fail("task '" + t.name + "' has robots " + robot_names(t) + ": say which with --robot", kExitUsage);
  const std::string robot = a.get("--robot").value_or(t.robots.empty() ? "" : t.robots[0].robot());
  auto tk = take_from_task(t, robot);
  if (!tk) return fail("task '" + t.name + "': " + tk.error().message + " (robots: " + robot_names(t) + ")", kExitUsage);
  if (auto st = write_whole_file(*take, format_take_csv(tk->clip)); st != kExitOk) return st;
  if (auto st = write_whole_file(*labels, format_labels_json(tk->labels)); st != kExitOk) return st;
  std::size_t examples = 0;
  for (const auto& g : t.robots[*find_robot(t, robot)].groups()) examples += g.examples.size();
  std::cerr << "exported task '" << t.name << "', robot " << robot << ": " << tk->clip.size() << " frames ("
            << std::fixed << std::setprecision(1) << tk->clip.duration() << " s) to " << *take << ", " << tk->labels.groups.size()
            << " groups to " << *labels;
  if (examples) std::cerr << "; its " << examples << " trigger examples are in the task JSON only";
  std::cerr << "\n";
  return kExitOk;
}

int export_task(TaskStore& store, const std::string& name, const Args& a) {
  auto t = store.load(name);
  if (!t) return store_error(t.error());
  if (a.get("--take") || a.get("--labels") || a.get("--robot")) return export_take(*t, a);
  const std::string json = task_to_json(*t);
  const auto out = a.get("--out");
  if (!out) {
    std::cout << json << "\n";
    return kExitOk;
  }
  if (auto st = write_whole_file(*out, json + "\n"); st != kExitOk) return st;
  std::cerr << "exported task '" << name << "' to " << *out << "\n";
  return kExitOk;
}

/// Stores a new task (`verb`: what the user asked, for the messages): one of that name is kept
/// unless `replace`, and never replaced while a running service acts it.
int store_new_task(TaskStore& store, const std::string& location, const AuthoredTask& t, bool replace, const char* verb) {
  if (replace) {
    auto busy = acted_by_running_service(location, store, t.name);
    if (!busy) return store_error(busy.error());
    if (!busy->empty()) return fail(*busy + "; nothing was " + verb, kExitUsage);
  } else {
    auto exists = has_task(store, t.name);
    if (!exists) return store_error(exists.error());
    if (*exists) return fail("task '" + t.name + "' already exists in " + store.location() + " (--replace replaces it)", kExitUsage);
  }
  if (auto s = store.save(t); !s) return store_error(s.error());
  std::cout << verb << " task '" << t.name << "' into " << store.location() << "\n";
  return kExitOk;
}

int import_task(TaskStore& store, const std::string& location, const std::string& file, bool replace) {
  std::ifstream in(file);
  if (!in) return fail("cannot read " + file, kExitUsage);
  std::stringstream text;
  text << in.rdbuf();
  auto t = task_from_json(text.str());
  if (!t) return fail(file + ": " + t.error().message, kExitUsage);
  if (t->name.empty()) return fail(file + ": field 'name' is empty; a stored task needs a name", kExitUsage);
  return store_new_task(store, location, *t, replace, "imported");
}

int author_task(TaskStore& store, const std::string& location, const std::string& name, const Args& a) {
  const auto take = a.get("--take"), labels = a.get("--labels");
  if (!take || !labels) return fail("tasks author needs --take A.csv and --labels A.json", kExitUsage);
  std::vector<std::string> robots;
  std::stringstream list(a.get("--robots").value_or("robot"));
  for (std::string r; std::getline(list, r, ',');) robots.push_back(r);
  auto recording = read_take(*take, *labels);
  if (!recording) return fail(recording.error().message, kExitUsage);
  auto t = task_from_take(*recording, name, robots);
  if (!t) return fail(t.error().message + " (--robots)", kExitUsage);
  if (auto st = store_new_task(store, location, *t, a.has("--replace"), "authored"); st != kExitOk) return st;
  std::size_t groups = 0;
  for (const auto& g : t->robots.front().groups()) groups += g.type == GroupType::Empty ? 0 : 1;
  std::cout << "  " << t->clip.size() << " frames at " << t->clip.rate_hz << " Hz (" << t->clip.duration() << " s), "
            << groups << " groups for " << robots.size() << " robot" << (robots.size() == 1 ? "" : "s")
            << "; act it with 'hrc collab cmd load task_id=" << name << "' and 'hrc collab cmd act'\n";
  return kExitOk;
}

int copy(TaskStore& from, const std::string& to_location, std::vector<std::string> names, bool replace) {
  if (names.empty()) {
    auto all = from.list();
    if (!all) return store_error(all.error());
    names = *all;
  }
  // Read and check everything first: a refused copy changes nothing.
  std::vector<AuthoredTask> tasks;
  for (const auto& n : names) {
    auto t = from.load(n);
    if (!t) return store_error(t.error());
    tasks.push_back(std::move(*t));
  }
  auto meta = from.meta_entries();
  if (!meta) return store_error(meta.error());
  auto to = open_store(to_location, from.scope());
  if (!to) return store_error(to.error());
  if (to->location() == from.location()) return fail("--to names the store being copied", kExitUsage);
  // The state copied is the instance's own there: a service running as that instance would lose it.
  auto holder = store::InstanceLock::holder_of(to_location, from.scope());
  if (!holder) return store_error(holder.error());
  if (*holder)
    return fail("instance '" + from.scope() + "' is running on " + to->location() + " (" + **holder +
                    "); copying would overwrite its state: stop it first, nothing was copied",
                kExitUsage);
  for (const auto& t : tasks) {
    auto exists = has_task(*to, t.name);
    if (!exists) return store_error(exists.error());
    if (*exists && !replace)
      return fail("task '" + t.name + "' already exists in " + to->location() + " (--replace replaces it)", kExitUsage);
    if (!*exists) continue;
    auto busy = acted_by_running_service(to_location, *to, t.name);
    if (!busy) return store_error(busy.error());
    if (!busy->empty()) return fail(*busy + "; nothing was copied", kExitUsage);
  }
  std::size_t done = 0;
  for (const auto& t : tasks) {
    if (auto s = to->save(t); !s) {
      std::cerr << "copied " << done << " of " << tasks.size() << " tasks before the failure\n";
      return store_error(s.error());
    }
    std::cout << "copied task '" << t.name << "' (current group " << current_groups(t) << ")\n";
    ++done;
  }
  for (const auto& [k, v] : *meta)
    if (auto s = to->set_meta(k, v); !s) return store_error(s.error());
  std::cout << "copied " << done << " task" << (done == 1 ? "" : "s") << " from " << from.location() << " to "
            << to->location() << "\n";
  return kExitOk;
}

}  // namespace

int cmd_tasks(int argc, char** argv) {
  auto a = parse_args(argc, argv, 2, {"--database", "--out", "--to", "--instance", "--take", "--labels", "--robots", "--robot"},
                      {"--help", "--replace"});
  if (!a) return fail(a.error().message, kExitUsage);
  if (a->has("--help") || a->positional.empty()) {
    (a->has("--help") ? std::cout : std::cerr) << kTasksUsage;
    return a->has("--help") ? kExitOk : kExitUsage;
  }
  const std::string action = a->positional[0];
  const std::vector<std::string> rest(a->positional.begin() + 1, a->positional.end());
  const auto one = [&](const char* what) -> std::optional<std::string> {
    if (rest.size() == 1) return rest[0];
    std::cerr << "error: tasks " << action << " needs one " << what << " (see --help)\n";
    return std::nullopt;
  };
  static const std::vector<std::string> kActions{"list", "show", "export", "import", "author", "copy", "remove"};
  if (std::find(kActions.begin(), kActions.end(), action) == kActions.end())
    return fail("unknown action '" + action + "' (list, show, export, import, author, copy, remove)", kExitUsage);
  if (action == "copy" && !a->get("--to")) return fail("tasks copy needs --to LOC", kExitUsage);
  if (action == "list" && !rest.empty()) return fail("tasks list takes no name", kExitUsage);

  const std::string location = a->get("--database").value_or(default_task_store_location());
  auto store = open_store(location, a->get("--instance").value_or(kDefaultInstance));
  if (!store) return store_error(store.error());
  if (action == "list") return list(*store);
  if (action == "copy") return copy(*store, *a->get("--to"), rest, a->has("--replace"));
  const auto arg = one(action == "import" ? "FILE" : "NAME");
  if (!arg) return kExitUsage;
  if (action == "show") return show(*store, location, *arg);
  if (action == "export") return export_task(*store, *arg, *a);
  if (action == "import") return import_task(*store, location, *arg, a->has("--replace"));
  if (action == "author") return author_task(*store, location, *arg, *a);
  auto exists = has_task(*store, *arg);  // remove: say so when there is no such task
  if (!exists) return store_error(exists.error());
  if (!*exists) return fail("no task named '" + *arg + "' in " + store->location(), kExitUsage);
  auto busy = acted_by_running_service(location, *store, *arg);
  if (!busy) return store_error(busy.error());
  if (!busy->empty()) return fail(*busy + "; nothing was removed", kExitUsage);
  if (auto s = store->remove(*arg); !s) return store_error(s.error());
  std::cout << "removed task '" << *arg << "' from " << store->location() << "\n";
  return kExitOk;
}

}  // namespace hrc::collaboration::cli
