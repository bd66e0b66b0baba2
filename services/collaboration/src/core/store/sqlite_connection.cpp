// SQLite implementation of SqlConnection (the task store's default: one file, no server).
#include <sqlite3.h>

#include <charconv>
#include <string>

#include "core/store/sql_connection.hpp"

namespace hrc::collaboration::store {

namespace {

std::string double_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form that reads back exactly
  return std::string(buf, r.ptr);
}

class SqliteConnection final : public SqlConnection {
 public:
  SqliteConnection(sqlite3* db, std::string file) : db_(db), location_(std::move(file)) {}
  ~SqliteConnection() override { sqlite3_close(db_); }
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  Status execute(std::string_view sql, const std::vector<SqlValue>& params) override {
    auto rows = run(sql, params, false);
    if (!rows) return rows.error();
    return {};
  }

  Result<std::vector<SqlRow>> query(std::string_view sql, const std::vector<SqlValue>& params) override {
    return run(sql, params, true);
  }

  Status transaction(const std::function<Status()>& body) override {
    if (auto s = execute("BEGIN IMMEDIATE", {}); !s) return s;
    auto s = body();
    if (!s) {
      (void)execute("ROLLBACK", {});
      return s;
    }
    if (auto c = execute("COMMIT", {}); !c) {
      (void)execute("ROLLBACK", {});
      return c;
    }
    return {};
  }

  std::string_view schema_lock_sql() const override { return {}; }
  std::string_view table_exists_sql() const override {
    return "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?";
  }
  const std::string& location() const override { return location_; }

 private:
  Error error(std::string_view sql) const {
    return make_error(ErrorCode::Io, "task store " + location_ + ": " + sqlite3_errmsg(db_) + " (in: " +
                                         std::string(sql.substr(0, 60)) + ")");
  }

  Result<std::vector<SqlRow>> run(std::string_view sql, const std::vector<SqlValue>& params, bool keep_rows) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &st, nullptr) != SQLITE_OK) {
      auto e = error(sql);
      sqlite3_finalize(st);
      return e;
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
      const int k = static_cast<int>(i + 1);
      if (auto* s = std::get_if<std::string>(&params[i]))
        sqlite3_bind_text(st, k, s->c_str(), static_cast<int>(s->size()), SQLITE_TRANSIENT);
      else if (auto* n = std::get_if<std::int64_t>(&params[i]))
        sqlite3_bind_int64(st, k, *n);
      else
        sqlite3_bind_double(st, k, std::get<double>(params[i]));
    }
    std::vector<SqlRow> rows;
    int rc = SQLITE_ROW;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      if (!keep_rows) continue;
      SqlRow row(static_cast<std::size_t>(sqlite3_column_count(st)));
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        if (sqlite3_column_type(st, c) == SQLITE_FLOAT) {
          row[static_cast<std::size_t>(c)] = double_text(sqlite3_column_double(st, c));
        } else if (const auto* t = sqlite3_column_text(st, c)) {
          row[static_cast<std::size_t>(c)] = reinterpret_cast<const char*>(t);
        }
      }
      rows.push_back(std::move(row));
    }
    if (rc != SQLITE_DONE) {
      auto e = error(sql);
      sqlite3_finalize(st);
      return e;
    }
    sqlite3_finalize(st);
    return rows;
  }

  sqlite3* db_;
  std::string location_;
};

}  // namespace

Result<std::unique_ptr<SqlConnection>> open_sqlite(const std::string& file) {
  sqlite3* db = nullptr;
  if (sqlite3_open(file.c_str(), &db) != SQLITE_OK) {
    std::string m = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return make_error(ErrorCode::Io, "task store: cannot open " + file + ": " + m);
  }
  sqlite3_busy_timeout(db, 5000);  // another process holding the file's lock: wait, do not fail
  // Write-ahead log: a reader (hrc collab tasks, a backup) never holds up the service's writes,
  // and a committed write costs one fsync of the log (bench_collab_store: 249 against 1353 us).
  // Where it cannot be had (":memory:", a file system without shared memory) the default journal
  // stays, which works too.
  sqlite3_exec(db, "PRAGMA journal_mode=WAL", nullptr, nullptr, nullptr);
  return std::unique_ptr<SqlConnection>(std::make_unique<SqliteConnection>(db, file));
}

}  // namespace hrc::collaboration::store
