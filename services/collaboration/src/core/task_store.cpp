#include "core/task_store.hpp"

#include <sqlite3.h>

#include <algorithm>

#include "core/task_json.hpp"

namespace hrc::collaboration {

namespace {

/// RAII prepared statement.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &s_, nullptr); }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() const { return s_; }
  void bind(int i, const std::string& v) { sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); }
  void bind(int i, sqlite3_int64 v) { sqlite3_bind_int64(s_, i, v); }
  void bind(int i, double v) { sqlite3_bind_double(s_, i, v); }
  int step() { return sqlite3_step(s_); }

 private:
  sqlite3_stmt* s_{nullptr};
  int rc_{SQLITE_ERROR};
};

Error db_error(sqlite3* db, const std::string& what) {
  return make_error(ErrorCode::Io, "task store: " + what + ": " + sqlite3_errmsg(db));
}

constexpr const char* kSchemaSql =
    "CREATE TABLE IF NOT EXISTS tasks(name TEXT PRIMARY KEY, json TEXT NOT NULL,"
    " updated TEXT DEFAULT CURRENT_TIMESTAMP);"
    "CREATE TABLE IF NOT EXISTS progress(task TEXT NOT NULL, robot TEXT NOT NULL,"
     " group_index INTEGER NOT NULL, PRIMARY KEY(task, robot));"
    "CREATE TABLE IF NOT EXISTS group_progress(task TEXT NOT NULL, robot TEXT NOT NULL,"
    " group_index INTEGER NOT NULL, fraction REAL NOT NULL, PRIMARY KEY(task, robot));"
    "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);";

}  // namespace

struct TaskStore::Impl {
  sqlite3* db{nullptr};
  ~Impl() { sqlite3_close(db); }
};

TaskStore::TaskStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TaskStore::TaskStore(TaskStore&&) noexcept = default;
TaskStore& TaskStore::operator=(TaskStore&&) noexcept = default;
TaskStore::~TaskStore() = default;

Result<TaskStore> TaskStore::open(const std::filesystem::path& file) {
  auto impl = std::make_unique<Impl>();
  if (sqlite3_open(file.string().c_str(), &impl->db) != SQLITE_OK)
    return db_error(impl->db, "cannot open " + file.string());
  char* msg = nullptr;
  if (sqlite3_exec(impl->db, kSchemaSql, nullptr, nullptr, &msg) != SQLITE_OK) {
    std::string m = msg ? msg : "?";
    sqlite3_free(msg);
    return make_error(ErrorCode::Io, "task store: schema: " + m);
  }
  return TaskStore(std::move(impl));
}

Status TaskStore::save(const AuthoredTask& task) {
  if (task.name.empty()) return make_error(ErrorCode::InvalidArgument, "task store: task has no name");
  Stmt st(impl_->db, "INSERT OR REPLACE INTO tasks(name, json) VALUES(?, ?)");
  if (!st.ok()) return db_error(impl_->db, "prepare save");
  st.bind(1, task.name);
  st.bind(2, task_to_json(task));
  if (st.step() != SQLITE_DONE) return db_error(impl_->db, "save '" + task.name + "'");
  for (std::size_t i = 0; i < task.current_group.size() && i < task.robots.size(); ++i) {
    if (auto s = save_progress(task.name, task.robots[i].robot(), task.current_group[i]); !s) return s;
    const double p = i < task.current_progress.size() ? task.current_progress[i] : 0.0;
    if (auto s = save_group_progress(task.name, task.robots[i].robot(), task.current_group[i], p); !s) return s;
  }
  return {};
}

Result<AuthoredTask> TaskStore::load(const std::string& name) const {
  Stmt st(impl_->db, "SELECT json FROM tasks WHERE name = ?");
  if (!st.ok()) return db_error(impl_->db, "prepare load");
  st.bind(1, name);
  if (st.step() != SQLITE_ROW) return make_error(ErrorCode::NotFound, "task store: no task named '" + name + "'");
  const auto* txt = reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0));
  auto task = task_from_json(txt ? txt : "");
  if (!task) return task.error();
  task->current_group.resize(task->robots.size(), 0);
  task->current_progress.assign(task->robots.size(), 0.0);
  for (std::size_t i = 0; i < task->robots.size(); ++i) {
    if (auto g = load_progress(name, task->robots[i].robot())) task->current_group[i] = *g;
    Stmt gp(impl_->db, "SELECT group_index, fraction FROM group_progress WHERE task = ? AND robot = ?");
    if (!gp.ok()) return db_error(impl_->db, "prepare load group_progress");
    gp.bind(1, name);
    gp.bind(2, task->robots[i].robot());
    if (gp.step() == SQLITE_ROW && static_cast<std::size_t>(sqlite3_column_int64(gp.get(), 0)) == task->current_group[i])
      task->current_progress[i] = std::clamp(sqlite3_column_double(gp.get(), 1), 0.0, 1.0);
  }
  return task;
}

Result<std::vector<std::string>> TaskStore::list() const {
  Stmt st(impl_->db, "SELECT name FROM tasks ORDER BY name");
  if (!st.ok()) return db_error(impl_->db, "prepare list");
  std::vector<std::string> out;
  while (st.step() == SQLITE_ROW) out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0)));
  return out;
}

Status TaskStore::remove(const std::string& name) {
  for (const char* sql : {"DELETE FROM tasks WHERE name = ?", "DELETE FROM progress WHERE task = ?",
                          "DELETE FROM group_progress WHERE task = ?"}) {
    Stmt st(impl_->db, sql);
    if (!st.ok()) return db_error(impl_->db, "prepare remove");
    st.bind(1, name);
    if (st.step() != SQLITE_DONE) return db_error(impl_->db, "remove '" + name + "'");
  }
  return {};
}

Status TaskStore::save_progress(const std::string& task, const std::string& robot, std::size_t group) {
  Stmt st(impl_->db, "INSERT OR REPLACE INTO progress(task, robot, group_index) VALUES(?, ?, ?)");
  if (!st.ok()) return db_error(impl_->db, "prepare save_progress");
  st.bind(1, task);
  st.bind(2, robot);
  st.bind(3, static_cast<sqlite3_int64>(group));
  if (st.step() != SQLITE_DONE) return db_error(impl_->db, "save_progress");
  return {};
}

Status TaskStore::save_group_progress(const std::string& task, const std::string& robot, std::size_t group,
                                      double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "task store: group progress of '" + task + "'/'" + robot + "' is " +
                                                      std::to_string(fraction) + ", must be in [0, 1]");
  Stmt st(impl_->db, "INSERT OR REPLACE INTO group_progress(task, robot, group_index, fraction) VALUES(?, ?, ?, ?)");
  if (!st.ok()) return db_error(impl_->db, "prepare save_group_progress");
  st.bind(1, task);
  st.bind(2, robot);
  st.bind(3, static_cast<sqlite3_int64>(group));
  st.bind(4, fraction);
  if (st.step() != SQLITE_DONE) return db_error(impl_->db, "save_group_progress");
  return {};
}

Result<std::size_t> TaskStore::load_progress(const std::string& task, const std::string& robot) const {
  Stmt st(impl_->db, "SELECT group_index FROM progress WHERE task = ? AND robot = ?");
  if (!st.ok()) return db_error(impl_->db, "prepare load_progress");
  st.bind(1, task);
  st.bind(2, robot);
  if (st.step() != SQLITE_ROW)
    return make_error(ErrorCode::NotFound, "task store: no progress for '" + task + "'/'" + robot + "'");
  return static_cast<std::size_t>(sqlite3_column_int64(st.get(), 0));
}

Status TaskStore::set_meta(const std::string& key, const std::string& value) {
  Stmt st(impl_->db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
  if (!st.ok()) return db_error(impl_->db, "prepare set_meta");
  st.bind(1, key);
  st.bind(2, value);
  if (st.step() != SQLITE_DONE) return db_error(impl_->db, "set_meta '" + key + "'");
  return {};
}

Result<std::string> TaskStore::meta(const std::string& key) const {
  Stmt st(impl_->db, "SELECT value FROM meta WHERE key = ?");
  if (!st.ok()) return db_error(impl_->db, "prepare meta");
  st.bind(1, key);
  if (st.step() != SQLITE_ROW) return make_error(ErrorCode::NotFound, "task store: no value for '" + key + "'");
  const auto* txt = reinterpret_cast<const char*>(sqlite3_column_text(st.get(), 0));
  return std::string(txt ? txt : "");
}

}  // namespace hrc::collaboration
