#include "core/task_store.hpp"

#include <algorithm>
#include <map>
#include <tuple>
#include <charconv>
#include <cstdlib>
#include <filesystem>

#include "core/store/sql_connection.hpp"
#include "core/task_json.hpp"

namespace hrc::collaboration {

namespace {

// Types both dialects read the same way (REAL is 4 bytes in PostgreSQL; BIGINT is SQLite's INTEGER).
constexpr const char* kSchema[] = {
    "CREATE TABLE IF NOT EXISTS tasks(name TEXT PRIMARY KEY, json TEXT NOT NULL,"
    " updated TEXT DEFAULT CURRENT_TIMESTAMP)",
    "CREATE TABLE IF NOT EXISTS acting_group(scope TEXT NOT NULL, task TEXT NOT NULL, robot TEXT NOT NULL,"
    " group_index BIGINT NOT NULL, PRIMARY KEY(scope, task, robot))",
    "CREATE TABLE IF NOT EXISTS acting_progress(scope TEXT NOT NULL, task TEXT NOT NULL, robot TEXT NOT NULL,"
    " group_index BIGINT NOT NULL, fraction DOUBLE PRECISION NOT NULL, PRIMARY KEY(scope, task, robot))",
    "CREATE TABLE IF NOT EXISTS service_state(scope TEXT NOT NULL, key TEXT NOT NULL, value TEXT NOT NULL,"
    " PRIMARY KEY(scope, key))",
};

/// The first layout (one service per database, no scope): its rows move into the opening scope.
/// Rows already there win (an older service that still writes the first layout must not keep a
/// newer one from starting; "WHERE true" lets SQLite parse ON CONFLICT after a SELECT).
struct Migration {
  const char* old_table;
  const char* copy;
};
constexpr Migration kMigrations[] = {
    {"progress", "INSERT INTO acting_group(scope, task, robot, group_index)"
                 " SELECT ?, task, robot, group_index FROM progress WHERE true ON CONFLICT DO NOTHING"},
    {"group_progress", "INSERT INTO acting_progress(scope, task, robot, group_index, fraction)"
                       " SELECT ?, task, robot, group_index, fraction FROM group_progress WHERE true ON CONFLICT DO NOTHING"},
    {"meta", "INSERT INTO service_state(scope, key, value) SELECT ?, key, value FROM meta WHERE true ON CONFLICT DO NOTHING"},
};

template <class T>
Result<T> number(const std::string& text, const store::SqlConnection& db, const char* column) {
  T v{};
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc{} || r.ptr != text.data() + text.size())
    return make_error(ErrorCode::Io, "task store " + db.location() + ": column " + column + " holds '" + text +
                                         "', not a number");
  return v;
}

Status valid_fraction(const std::string& task, const std::string& robot, double fraction) {
  if (fraction >= 0.0 && fraction <= 1.0) return {};
  return make_error(ErrorCode::InvalidArgument, "task store: group progress of '" + task + "'/'" + robot + "' is " +
                                                    std::to_string(fraction) + ", must be in [0, 1]");
}

Status valid_positions(const std::string& task, const std::vector<RobotPosition>& robots) {
  for (const auto& r : robots)
    if (auto s = valid_fraction(task, r.robot, r.progress); !s) return s;
  return {};
}

}  // namespace

std::string default_task_store_location() {
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) return (std::filesystem::path(x) / "hrc" / "collaboration.db").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (std::filesystem::path(h) / ".local/state/hrc/collaboration.db").string();
  return (std::filesystem::temp_directory_path() / "hrc" / "collaboration.db").string();
}

TaskStore::TaskStore(std::unique_ptr<store::SqlConnection> db, std::string scope)
    : db_(std::move(db)), scope_(std::move(scope)) {}
TaskStore::TaskStore(TaskStore&&) noexcept = default;
TaskStore& TaskStore::operator=(TaskStore&&) noexcept = default;
TaskStore::~TaskStore() = default;

Result<TaskStore> TaskStore::open(const std::string& location, const std::string& scope) {
  auto db = store::is_postgres_uri(location) ? store::open_postgres(location) : store::open_sqlite(location);
  if (!db) return db.error();
  auto& c = **db;
  // Two services starting on one fresh PostgreSQL database would race to create the tables.
  const Status schema = c.transaction([&]() -> Status {
    if (!c.schema_lock_sql().empty())
      if (auto s = c.execute(c.schema_lock_sql()); !s) return s;
    for (const char* sql : kSchema)
      if (auto s = c.execute(sql); !s) return s;
    for (const auto& m : kMigrations) {
      auto exists = c.query(c.table_exists_sql(), {std::string(m.old_table)});
      if (!exists) return exists.error();
      if (exists->empty()) continue;
      if (auto s = c.execute(m.copy, {scope}); !s) return s;
      if (auto s = c.execute(std::string("DROP TABLE ") + m.old_table); !s) return s;
    }
    return {};
  });
  if (!schema) return make_error(ErrorCode::Io, schema.error().message + " (creating the tables)");
  return TaskStore(std::move(*db), scope);
}

const std::string& TaskStore::location() const { return db_->location(); }

Status TaskStore::save(const AuthoredTask& task) {
  if (task.name.empty()) return make_error(ErrorCode::InvalidArgument, "task store: task has no name");
  std::vector<RobotPosition> robots;
  for (std::size_t i = 0; i < task.current_group.size() && i < task.robots.size(); ++i)
    robots.push_back({task.robots[i].robot(), task.current_group[i],
                      i < task.current_progress.size() ? task.current_progress[i] : 0.0});
  if (auto s = valid_positions(task.name, robots); !s) return s;
  const std::string json = task_to_json(task);
  return db_->transaction([&]() -> Status {
    if (auto s = db_->execute("INSERT INTO tasks(name, json) VALUES(?, ?) ON CONFLICT(name) DO UPDATE SET"
                              " json = excluded.json, updated = CURRENT_TIMESTAMP",
                              {task.name, json});
        !s)
      return s;
    return put_positions(task.name, robots);
  });
}

Result<AuthoredTask> TaskStore::load(const std::string& name) const {
  auto rows = db_->query("SELECT json FROM tasks WHERE name = ?", {name});
  if (!rows) return rows.error();
  if (rows->empty()) return make_error(ErrorCode::NotFound, "task store: no task named '" + name + "'");
  auto task = task_from_json(rows->front()[0]);
  if (!task) return task.error();
  task->current_group.assign(task->robots.size(), 0);  // the position is the scope's, not the JSON's
  task->current_progress.assign(task->robots.size(), 0.0);
  auto stored = read_positions(name, true);
  if (!stored) return stored.error();
  for (const auto& p : *stored)
    if (const auto ri = find_robot(*task, p.position.robot)) {
      task->current_group[*ri] = p.position.group;
      task->current_progress[*ri] = p.position.progress;
    }
  return task;
}

Result<std::vector<ScopedPosition>> TaskStore::positions(const std::string& task) const {
  return read_positions(task, false);
}

Result<std::vector<ScopedPosition>> TaskStore::read_positions(const std::string& task, bool this_scope) const {
  const std::string where = this_scope ? " WHERE task = ? AND scope = ?" : " WHERE task = ?";
  std::vector<store::SqlValue> params{task};
  if (this_scope) params.emplace_back(scope_);
  auto groups = db_->query("SELECT scope, robot, group_index FROM acting_group" + where + " ORDER BY scope, robot", params);
  if (!groups) return groups.error();
  auto progress = db_->query("SELECT scope, robot, group_index, fraction FROM acting_progress" + where, params);
  if (!progress) return progress.error();
  std::vector<ScopedPosition> out;
  std::map<std::pair<std::string, std::string>, std::size_t> index;  // (scope, robot) -> out
  for (auto& r : *groups) {
    auto g = number<std::size_t>(r[2], *db_, "acting_group.group_index");
    if (!g) return g.error();
    index[{r[0], r[1]}] = out.size();
    out.push_back({std::move(r[0]), {std::move(r[1]), *g, 0.0}});
  }
  for (auto& r : *progress) {
    auto g = number<std::size_t>(r[2], *db_, "acting_progress.group_index");
    auto f = number<double>(r[3], *db_, "acting_progress.fraction");
    if (!g) return g.error();
    if (!f) return f.error();
    auto it = index.find({r[0], r[1]});
    if (it == index.end()) {  // no group recorded: the robot is at group 0
      index[{r[0], r[1]}] = out.size();
      out.push_back({r[0], {r[1], 0, 0.0}});
      it = index.find({r[0], r[1]});
    }
    auto& p = out[it->second].position;
    if (*g == p.group) p.progress = std::clamp(*f, 0.0, 1.0);  // only where recorded in that same group
  }
  std::sort(out.begin(), out.end(), [](const ScopedPosition& x, const ScopedPosition& y) {
    return std::tie(x.scope, x.position.robot) < std::tie(y.scope, y.position.robot);
  });
  return out;
}

Result<std::vector<std::string>> TaskStore::list() const {
  auto rows = db_->query("SELECT name FROM tasks ORDER BY name");
  if (!rows) return rows.error();
  std::vector<std::string> out;
  out.reserve(rows->size());
  for (auto& r : *rows) out.push_back(std::move(r[0]));
  return out;
}

Status TaskStore::remove(const std::string& name) {
  return db_->transaction([&]() -> Status {
    for (const char* sql : {"DELETE FROM tasks WHERE name = ?", "DELETE FROM acting_group WHERE task = ?",
                            "DELETE FROM acting_progress WHERE task = ?"})
      if (auto s = db_->execute(sql, {name}); !s) return s;
    return {};
  });
}

Status TaskStore::put_progress(const std::string& task, const std::string& robot, std::size_t group) {
  return db_->execute("INSERT INTO acting_group(scope, task, robot, group_index) VALUES(?, ?, ?, ?)"
                      " ON CONFLICT(scope, task, robot) DO UPDATE SET group_index = excluded.group_index",
                      {scope_, task, robot, static_cast<std::int64_t>(group)});
}

Status TaskStore::put_group_progress(const std::string& task, const std::string& robot, std::size_t group,
                                     double fraction) {
  return db_->execute("INSERT INTO acting_progress(scope, task, robot, group_index, fraction) VALUES(?, ?, ?, ?, ?)"
                      " ON CONFLICT(scope, task, robot) DO UPDATE SET group_index = excluded.group_index,"
                      " fraction = excluded.fraction",
                      {scope_, task, robot, static_cast<std::int64_t>(group), fraction});
}

Status TaskStore::save_progress(const std::string& task, const std::string& robot, std::size_t group) {
  return put_progress(task, robot, group);
}

Status TaskStore::save_group_progress(const std::string& task, const std::string& robot, std::size_t group,
                                      double fraction) {
  if (auto s = valid_fraction(task, robot, fraction); !s) return s;
  return put_group_progress(task, robot, group, fraction);
}

Status TaskStore::save_position(const std::string& task, const std::vector<RobotPosition>& robots) {
  if (auto s = valid_positions(task, robots); !s) return s;
  return db_->transaction([&]() -> Status { return put_positions(task, robots); });
}

Status TaskStore::put_positions(const std::string& task, const std::vector<RobotPosition>& robots) {
  for (const auto& r : robots) {
    if (auto s = put_progress(task, r.robot, r.group); !s) return s;
    if (auto s = put_group_progress(task, r.robot, r.group, r.progress); !s) return s;
  }
  return {};
}

Result<std::size_t> TaskStore::load_progress(const std::string& task, const std::string& robot) const {
  auto rows = db_->query("SELECT group_index FROM acting_group WHERE scope = ? AND task = ? AND robot = ?",
                         {scope_, task, robot});
  if (!rows) return rows.error();
  if (rows->empty()) return make_error(ErrorCode::NotFound, "task store: no progress for '" + task + "'/'" + robot + "'");
  return number<std::size_t>(rows->front()[0], *db_, "acting_group.group_index");
}

Status TaskStore::set_meta(const std::string& key, const std::string& value) {
  return db_->execute("INSERT INTO service_state(scope, key, value) VALUES(?, ?, ?)"
                      " ON CONFLICT(scope, key) DO UPDATE SET value = excluded.value",
                      {scope_, key, value});
}

Result<std::vector<std::pair<std::string, std::string>>> TaskStore::meta_entries() const {
  auto rows = db_->query("SELECT key, value FROM service_state WHERE scope = ? ORDER BY key", {scope_});
  if (!rows) return rows.error();
  std::vector<std::pair<std::string, std::string>> out;
  for (auto& r : *rows) out.emplace_back(std::move(r[0]), std::move(r[1]));
  return out;
}

Result<std::string> TaskStore::meta(const std::string& key) const {
  auto rows = db_->query("SELECT value FROM service_state WHERE scope = ? AND key = ?", {scope_, key});
  if (!rows) return rows.error();
  if (rows->empty()) return make_error(ErrorCode::NotFound, "task store: no value for '" + key + "'");
  return std::move(rows->front()[0]);
}

}  // namespace hrc::collaboration
