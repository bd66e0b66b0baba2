// One acting service per scope of a task store (see instance_lock.hpp): a byte-range lock of a
// file next to an SQLite store, a session advisory lock on PostgreSQL.
#include "core/store/instance_lock.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <thread>

#include "core/store/sql_connection.hpp"

namespace hrc::collaboration::store {

namespace {

using Clock = std::chrono::steady_clock;

/// The advisory lock class of scopes (the schema lock is 7283001).
constexpr const char* kTakeSql = "SELECT pg_try_advisory_lock(7283002, hashtext(?)), pg_backend_pid()";

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Status ensure_holders_table(SqlConnection& db) {
  return db.transaction([&]() -> Status {
    if (const auto lock = db.schema_lock_sql(); !lock.empty()) {
      if (auto s = db.execute(lock); !s) return s;
    }
    return db.execute(
        "CREATE TABLE IF NOT EXISTS instance_holders (scope TEXT PRIMARY KEY, holder TEXT NOT NULL, since TEXT NOT NULL)");
  });
}

Status write_holder(SqlConnection& db, const std::string& scope) {
  return db.execute(
      "INSERT INTO instance_holders (scope, holder, since) VALUES (?, ?, ?) "
      "ON CONFLICT (scope) DO UPDATE SET holder = excluded.holder, since = excluded.since",
      {scope, InstanceLock::this_holder(), utc_now()});
}

/// "pid 12 on host a, since 2026-...Z", or what is known when the holder has not written it yet.
std::string read_holder(SqlConnection& db, const std::string& scope) {
  auto rows = db.query("SELECT holder, since FROM instance_holders WHERE scope = ?", {scope});
  if (!rows || rows->empty()) return "a service that has not said who it is yet";
  return (*rows)[0][0] + ", since " + (*rows)[0][1];
}

Error held_error(const SqlConnection& db, const std::string& scope, const std::string& holder) {
  return make_error(ErrorCode::Conflict,
                    "scope '" + scope + "' of task store " + db.location() + " is held by " + holder);
}

/// Tries `take` until it holds or `wait_s` has passed; `holder` says who is in the way.
template <typename Take>
Status take_within(const InstanceLock::Options& o, SqlConnection& db, const std::string& scope, Take take) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.wait_s);
  bool told = false;
  for (;;) {
    auto taken = take();
    if (!taken) return taken.error();
    if (*taken) return {};
    const std::string holder = read_holder(db, scope);
    if (Clock::now() >= deadline) return held_error(db, scope, holder);
    if (!told && o.on_wait) o.on_wait(holder);
    told = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// The byte of `<file>-instances` that stands for a scope.
struct flock scope_byte(const std::string& scope) {
  struct flock byte {};
  byte.l_type = F_WRLCK;
  byte.l_whence = SEEK_SET;
  byte.l_start = static_cast<off_t>(fnv1a(scope) % (1ull << 40));
  byte.l_len = 1;
  return byte;
}

/// SQLite: an open-file-description lock on one byte of `<file>-instances` (byte = hash of the
/// scope). The kernel drops it when the process ends, however it ends.
class FileInstanceLock final : public InstanceLock {
 public:
  explicit FileInstanceLock(int fd) : fd_(fd) {}
  ~FileInstanceLock() override {
    if (fd_ >= 0) ::close(fd_);
  }
  std::string lost() const override { return {}; }

 private:
  int fd_;
};

Result<std::unique_ptr<InstanceLock>> acquire_file(const std::string& file, const std::string& scope,
                                                   const InstanceLock::Options& o) {
  if (file.empty() || file == ":memory:") return std::unique_ptr<InstanceLock>(new FileInstanceLock(-1));
  auto db = open_sqlite(file);
  if (!db) return db.error();
  if (auto s = ensure_holders_table(**db); !s) return s.error();
  const std::string path = file + "-instances";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return make_error(ErrorCode::Io, "task store " + file + ": cannot open " + path + ": " + std::strerror(errno));
  auto lock = std::unique_ptr<InstanceLock>(new FileInstanceLock(fd));
  struct flock byte = scope_byte(scope);
  auto take = [&]() -> Result<bool> {
    if (::fcntl(fd, F_OFD_SETLK, &byte) == 0) return true;
    if (errno == EAGAIN || errno == EACCES) return false;
    return make_error(ErrorCode::Io, "task store " + file + ": cannot lock " + path + ": " + std::strerror(errno));
  };
  if (auto s = take_within(o, **db, scope, take); !s) return s.error();
  if (auto s = write_holder(**db, scope); !s) return s.error();
  return lock;
}

/// PostgreSQL: a session advisory lock, on a connection of its own. The connection re-connects
/// by itself after a break, in a new session without the lock, so a thread checks the session
/// every check period and takes the lock again in a new one; when another service took it in
/// between, the lock is lost.
class PostgresInstanceLock final : public InstanceLock {
 public:
  struct State {
    std::unique_ptr<SqlConnection> db;
    std::string scope;
    std::string session;  // pg_backend_pid() of the session holding the lock
    double period_s{1.0};
    std::mutex m;
    std::condition_variable cv;
    bool stop{false}, done{false};
    std::string lost;
  };

  explicit PostgresInstanceLock(std::shared_ptr<State> s) : state_(std::move(s)) {
    std::thread([s = state_] { watch(*s); }).detach();
  }
  ~PostgresInstanceLock() override {
    std::unique_lock<std::mutex> l(state_->m);
    state_->stop = true;
    state_->cv.notify_all();
    // The connection closes (and the lock with it) when the thread ends; a frozen server may keep
    // it in a query, and then the process's end closes it.
    state_->cv.wait_for(l, std::chrono::seconds(2), [&] { return state_->done; });
  }
  std::string lost() const override {
    std::lock_guard<std::mutex> l(state_->m);
    return state_->lost;
  }

  /// Makes the server drop the session within about 11 s when this machine vanishes (keepalives
  /// every 2 s after 5 s idle, 3 unanswered; or 10 s of unacknowledged data), so that a restart
  /// elsewhere can take the scope. Ignored on a Unix socket; best effort (a server before
  /// PostgreSQL 12 has no tcp_user_timeout).
  static void set_keepalives(SqlConnection& db) {
    for (const char* sql : {"SET tcp_keepalives_idle = 5", "SET tcp_keepalives_interval = 2",
                            "SET tcp_keepalives_count = 3", "SET tcp_user_timeout = 10000"})
      (void)db.execute(sql);
  }

  /// Takes the lock in the current session: true and the session's id, or false when held.
  static Result<bool> take(State& s) {
    set_keepalives(*s.db);
    auto rows = s.db->query(kTakeSql, {s.scope});
    if (!rows) return rows.error();
    if (rows->empty() || (*rows)[0].size() < 2) return make_error(ErrorCode::Io, "task store: no answer to the lock query");
    if ((*rows)[0][0] != "t") return false;
    s.session = (*rows)[0][1];
    return true;
  }

 private:
  static void watch(State& s) {
    std::unique_lock<std::mutex> l(s.m);
    while (!s.stop && s.lost.empty()) {
      s.cv.wait_for(l, std::chrono::duration<double>(s.period_s), [&] { return s.stop; });
      if (s.stop) break;
      l.unlock();
      std::string lost;
      if (auto rows = s.db->query("SELECT pg_backend_pid()"); rows && !rows->empty() && (*rows)[0][0] != s.session) {
        // A new session: the old one (and its lock) is gone.
        auto taken = take(s);
        if (taken && *taken) (void)write_holder(*s.db, s.scope);
        else if (taken) lost = "the connection to " + s.db->location() + " broke, and " + read_holder(*s.db, s.scope) +
                               " took scope '" + s.scope + "' before this service could take it back";
      }  // else the same session (the lock is held), or the server does not answer (try again)
      l.lock();
      if (!lost.empty()) s.lost = lost;
    }
    s.db.reset();  // closes the session: the lock is released
    s.done = true;
    s.cv.notify_all();
  }

  std::shared_ptr<State> state_;
};

Result<std::unique_ptr<InstanceLock>> acquire_postgres(const std::string& uri, const std::string& scope,
                                                       const InstanceLock::Options& o) {
  auto db = open_postgres(uri);
  if (!db) return db.error();
  auto state = std::make_shared<PostgresInstanceLock::State>();
  state->db = std::move(*db);
  state->scope = scope;
  state->period_s = o.check_period_s;
  if (auto s = ensure_holders_table(*state->db); !s) return s.error();
  if (auto s = take_within(o, *state->db, scope, [&] { return PostgresInstanceLock::take(*state); }); !s)
    return s.error();
  if (auto s = write_holder(*state->db, scope); !s) return s.error();
  return std::unique_ptr<InstanceLock>(new PostgresInstanceLock(std::move(state)));
}

}  // namespace

Result<std::optional<std::string>> InstanceLock::holder_of(const std::string& location, const std::string& scope) {
  if (is_postgres_uri(location)) {
    auto db = open_postgres(location);
    if (!db) return db.error();
    auto rows = (*db)->query("SELECT pg_try_advisory_lock(7283002, hashtext(?))", {scope});
    if (!rows) return rows.error();
    if (!rows->empty() && (*rows)[0][0] == "t") return std::optional<std::string>{};  // closing the session frees it
    return std::optional<std::string>{read_holder(**db, scope)};
  }
  if (location.empty() || location == ":memory:") return std::optional<std::string>{};
  const std::string path = location + "-instances";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::optional<std::string>{};  // no service has ever locked a scope here
  struct flock byte = scope_byte(scope);
  const int r = ::fcntl(fd, F_OFD_GETLK, &byte);
  ::close(fd);
  if (r != 0) return make_error(ErrorCode::Io, "task store " + location + ": cannot test " + path + ": " + std::strerror(errno));
  if (byte.l_type == F_UNLCK) return std::optional<std::string>{};
  auto db = open_sqlite(location);
  if (!db) return db.error();
  return std::optional<std::string>{read_holder(**db, scope)};
}

std::string InstanceLock::this_holder() {
  char host[256] = "?";
  (void)gethostname(host, sizeof host - 1);
  return "pid " + std::to_string(::getpid()) + " on host " + host;
}

Result<std::unique_ptr<InstanceLock>> InstanceLock::acquire(const std::string& location, const std::string& scope,
                                                            const Options& options) {
  if (is_postgres_uri(location)) return acquire_postgres(location, scope, options);
  return acquire_file(location, scope, options);
}

}  // namespace hrc::collaboration::store
