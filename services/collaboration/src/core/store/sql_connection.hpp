#pragma once
/// @file sql_connection.hpp
/// The little SQL the task store needs, behind one interface so that the same statements run on
/// SQLite (a file, the default) and on PostgreSQL (a server several services or machines share).
/// Statements use `?` placeholders and the SQL both dialects accept (`INSERT ... ON CONFLICT`).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/result.hpp"

namespace hrc::collaboration::store {

/// A bound parameter.
using SqlValue = std::variant<std::string, std::int64_t, double>;
/// One result row, every column as text (doubles in their shortest exact form).
using SqlRow = std::vector<std::string>;

/// One open database. Not thread-safe; use one per thread.
class SqlConnection {
 public:
  virtual ~SqlConnection() = default;
  /// Runs a statement; rows it returns are dropped.
  virtual Status execute(std::string_view sql, const std::vector<SqlValue>& params = {}) = 0;
  /// Runs a query and returns its rows.
  virtual Result<std::vector<SqlRow>> query(std::string_view sql, const std::vector<SqlValue>& params = {}) = 0;
  /// Runs body's statements as one transaction: all of them take effect or none does.
  virtual Status transaction(const std::function<Status()>& body) = 0;
  /// A statement that serialises schema creation between processes ("" when not needed).
  virtual std::string_view schema_lock_sql() const = 0;
  /// A query with one parameter, a table name, that returns a row if that table exists.
  virtual std::string_view table_exists_sql() const = 0;
  /// The location as it may be logged (no password).
  virtual const std::string& location() const = 0;
};

/// True for a PostgreSQL connection URI (`postgresql://...` or `postgres://...`).
bool is_postgres_uri(std::string_view location);
/// The location with any password replaced by `***` (user:PASSWORD@ and password=PASSWORD).
std::string redact_password(std::string_view location);

/// Opens (creates) an SQLite database file; ":memory:" works too.
Result<std::unique_ptr<SqlConnection>> open_sqlite(const std::string& file);
/// Connects to PostgreSQL with a libpq URI, e.g. `postgresql:///hrc?host=/run/postgresql`. A
/// connection that breaks (server restarted) is re-established once per statement or transaction.
Result<std::unique_ptr<SqlConnection>> open_postgres(const std::string& uri);

}  // namespace hrc::collaboration::store
