// PostgreSQL implementation of SqlConnection (libpqxx), for task stores that several services,
// containers or machines share. The only translation unit that includes libpqxx.
#include <pqxx/pqxx>

#include <charconv>
#include <memory>
#include <string>

#include "core/store/sql_connection.hpp"

namespace hrc::collaboration::store {

namespace {

/// `?` placeholders become PostgreSQL's `$1, $2, ...` (the store's statements have no `?` in literals).
std::string numbered(std::string_view sql) {
  std::string out;
  int n = 0;
  for (char c : sql) {
    if (c == '?') out += "$" + std::to_string(++n);
    else out += c;
  }
  return out;
}

std::vector<std::string> as_text(const std::vector<SqlValue>& params) {
  std::vector<std::string> out;
  out.reserve(params.size());
  for (const auto& p : params) {
    if (auto* s = std::get_if<std::string>(&p)) {
      out.push_back(*s);
    } else if (auto* n = std::get_if<std::int64_t>(&p)) {
      out.push_back(std::to_string(*n));
    } else {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, std::get<double>(p));
      out.emplace_back(buf, r.ptr);
    }
  }
  return out;
}

/// libpq waits for an unreachable TCP host for minutes by default; a service must fail in seconds.
std::string with_connect_timeout(const std::string& uri) {
  if (uri.find("connect_timeout=") != std::string::npos) return uri;
  return uri + (uri.find('?') == std::string::npos ? "?" : "&") + "connect_timeout=5";
}

class PostgresConnection final : public SqlConnection {
 public:
  explicit PostgresConnection(std::string uri) : uri_(with_connect_timeout(uri)), location_(redact_password(uri)) {}

  Status connect() {
    try {
      conn_ = std::make_unique<pqxx::connection>(uri_);
      pqxx::nontransaction q(*conn_);
      q.exec0("SET client_min_messages = warning");  // no NOTICE for CREATE TABLE IF NOT EXISTS
      return {};
    } catch (const std::exception& e) {
      conn_.reset();
      return make_error(ErrorCode::Io, "task store " + location_ + ": cannot connect: " + trimmed(e.what()));
    }
  }

  Status execute(std::string_view sql, const std::vector<SqlValue>& params) override {
    auto r = run(sql, params);
    if (!r) return r.error();
    return {};
  }

  Result<std::vector<SqlRow>> query(std::string_view sql, const std::vector<SqlValue>& params) override {
    return run(sql, params);
  }

  Status transaction(const std::function<Status()>& body) override {
    for (int attempt = 0;; ++attempt) {
      broken_ = false;
      Status s = in_transaction(body);
      if (s || !broken_ || attempt == 1) return s;
      if (auto c = connect(); !c) return c;  // the server came back: run the whole body again
    }
  }

  std::string_view schema_lock_sql() const override { return "SELECT pg_advisory_xact_lock(7283001)"; }
  std::string_view table_exists_sql() const override {
    return "SELECT 1 FROM information_schema.tables WHERE table_schema = current_schema() AND table_name = ?";
  }
  const std::string& location() const override { return location_; }

 private:
  /// libpq's multi-line messages on one line.
  static std::string trimmed(const std::string& m) {
    std::string out;
    for (char c : m) {
      const bool space = c == '\n' || c == '\t' || c == ' ';
      if (space && (out.empty() || out.back() == ' ')) continue;
      out += space ? ' ' : c;
    }
    if (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  }

  Error error(std::string_view sql, const std::string& what) const {
    return make_error(ErrorCode::Io, "task store " + location_ + ": " + trimmed(what) + " (in: " +
                                         std::string(sql.substr(0, 60)) + ")");
  }

  Status in_transaction(const std::function<Status()>& body) {
    if (!conn_) {
      if (auto c = connect(); !c) return c;
    }
    try {
      pqxx::work tx(*conn_);
      tx_ = &tx;
      Status s = body();
      tx_ = nullptr;
      if (!s) return s;  // ~work aborts
      tx.commit();
      return {};
    } catch (const pqxx::broken_connection& e) {
      tx_ = nullptr;
      broken_ = true;
      return error("transaction", e.what());
    } catch (const std::exception& e) {
      tx_ = nullptr;
      return error("transaction", e.what());
    }
  }

  Result<std::vector<SqlRow>> run(std::string_view sql, const std::vector<SqlValue>& params) {
    const std::string text = numbered(sql);
    const auto values = as_text(params);
    for (int attempt = 0;; ++attempt) {
      if (!conn_ && !tx_) {
        if (auto c = connect(); !c) return c.error();
      }
      try {
        pqxx::result r;
        if (tx_) {
          r = tx_->exec_params(text, pqxx::prepare::make_dynamic_params(values));
        } else {
          pqxx::nontransaction q(*conn_);
          r = q.exec_params(text, pqxx::prepare::make_dynamic_params(values));
        }
        std::vector<SqlRow> rows;
        rows.reserve(r.size());
        for (const auto& row : r) {
          SqlRow out;
          for (const auto& f : row) out.emplace_back(f.is_null() ? "" : f.c_str());
          rows.push_back(std::move(out));
        }
        return rows;
      } catch (const pqxx::broken_connection& e) {
        // Inside a transaction the whole body is retried by transaction(); a single statement here.
        broken_ = true;
        if (tx_ || attempt == 1) return error(sql, e.what());
        conn_.reset();
      } catch (const std::exception& e) {
        return error(sql, e.what());
      }
    }
  }

  std::string uri_;
  std::string location_;
  std::unique_ptr<pqxx::connection> conn_;
  pqxx::work* tx_{nullptr};
  bool broken_{false};
};

}  // namespace

Result<std::unique_ptr<SqlConnection>> open_postgres(const std::string& uri) {
  auto c = std::make_unique<PostgresConnection>(uri);
  if (auto s = c->connect(); !s) return s.error();
  return std::unique_ptr<SqlConnection>(std::move(c));
}

}  // namespace hrc::collaboration::store
