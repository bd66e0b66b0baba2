#pragma once
// A private PostgreSQL server for tests: initdb in a fresh directory, listening only on a Unix
// socket in that directory (no TCP at all), trust authentication, one database "hrc". As root the
// server runs as the `postgres` user (initdb refuses root). Removed with the object. For several
// machines: it can also listen on an address inside a test network namespace, with a password.
#include <fcntl.h>
#include <signal.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace hrc::collaboration::testing {

class PostgresServer {
 public:
  struct Options {
    std::string netns;      ///< run the server in this network namespace ("" = the test's own)
    std::string listen_ip;  ///< also listen on TCP at this address, port 5432 ("" = Unix socket only)
    std::string password;   ///< the postgres user's password, required over TCP (scram-sha-256)
  };

  /// Starts the server; nullptr with the reason in `why` when it cannot (no PostgreSQL installed, ...).
  static std::unique_ptr<PostgresServer> start(std::string& why, const Options& options = {}) {
    const std::string bin = bin_dir();
    if (bin.empty()) {
      why = "no /usr/lib/postgresql/*/bin/initdb: install the postgresql package (tools/install-deps)";
      return nullptr;
    }
    char tmpl[] = "/tmp/hrc-pg-XXXXXX";
    if (!mkdtemp(tmpl)) {
      why = "mkdtemp failed";
      return nullptr;
    }
    std::unique_ptr<PostgresServer> s(new PostgresServer(bin, tmpl));
    s->options_ = options;
    if (geteuid() == 0) {
      const passwd* pw = getpwnam("postgres");
      if (!pw || chown(tmpl, pw->pw_uid, pw->pw_gid) != 0) {
        why = "running as root needs the postgres user (postgresql package) to own " + s->dir_;
        return nullptr;
      }
    }
    std::vector<std::string> initdb{bin + "/initdb", "-D", s->dir_ + "/data", "-U", "postgres", "-E", "UTF8", "--no-sync"};
    if (options.password.empty()) {
      initdb.insert(initdb.end(), {"-A", "trust"});
    } else {
      std::ofstream(s->dir_ + "/pwfile") << options.password << "\n";
      initdb.insert(initdb.end(), {"--pwfile=" + s->dir_ + "/pwfile", "--auth-local=trust", "--auth-host=scram-sha-256"});
    }
    if (!s->run(initdb, why)) return nullptr;
    if (!options.listen_ip.empty())  // clients on the other "machine": any address of the server's subnet
      std::ofstream(s->dir_ + "/data/pg_hba.conf", std::ios::app) << "host all all samenet scram-sha-256\n";
    if (!s->start_server(why) ||
        !s->create_database("hrc", why))
      return nullptr;
    return s;
  }

  ~PostgresServer() {
    std::string ignored;
    if (running_) {
      signal_all(SIGCONT, ignored);  // a test that failed while the server was frozen
      run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "immediate", "-w", "stop"}, ignored);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  /// The location of database `db` over TCP, with the password (Options::listen_ip).
  std::string tcp_uri(const std::string& db = "hrc") const {
    return "postgresql://postgres:" + options_.password + "@" + options_.listen_ip + ":5432/" + db;
  }
  /// The store location of database `db` on this server.
  std::string uri(const std::string& db = "hrc") const {
    return "postgresql:///" + db + "?host=" + dir_ + "&user=postgres";
  }
  const std::string& socket_dir() const { return dir_; }

  /// Stops at once (as a crash would: connections break) and starts again on the same data.
  bool restart(std::string& why) {
    if (!stop(why)) return false;
    return start_server(why);
  }
  bool stop(std::string& why) {
    running_ = false;
    return run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "immediate", "-w", "stop"}, why);
  }
  /// Starts the (stopped) server again on its data.
  bool start_server(std::string& why) {
    // listen_addresses '' : no TCP socket at all; the Unix socket lives in dir_.
    const std::string listen = options_.listen_ip.empty() ? "''" : options_.listen_ip;
    if (!run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-w", "-t", "30", "-l", dir_ + "/server.log", "-o",
              "-c listen_addresses=" + listen + " -k " + dir_ + " -c fsync=off", "start"},
             why, options_.netns))
      return false;
    running_ = true;
    return true;
  }
  /// SIGSTOPs (SIGCONTs) the server and every process of it: connections stay open but nothing
  /// answers, as with a server that hangs or a network that drops packets.
  bool freeze(std::string& why) const { return signal_all(SIGSTOP, why); }
  bool thaw(std::string& why) const { return signal_all(SIGCONT, why); }
  /// Creates one more database on the server.
  bool create_database(const std::string& name, std::string& why) const {
    return run({bin_ + "/createdb", "-h", dir_, "-U", "postgres", name}, why);
  }

 private:
  PostgresServer(std::string bin, std::string dir) : bin_(std::move(bin)), dir_(std::move(dir)) {}

  static std::string bin_dir() {
    std::string best;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/usr/lib/postgresql", ec))
      if (std::filesystem::exists(e.path() / "bin" / "initdb") && e.path().string() > best) best = e.path().string();
    return best.empty() ? best : best + "/bin";
  }

  bool signal_all(int sig, std::string& why) const {
    std::ifstream pidfile(dir_ + "/data/postmaster.pid");
    pid_t postmaster = 0;
    if (!(pidfile >> postmaster) || postmaster <= 0) {
      why = "no postmaster.pid in " + dir_ + "/data";
      return false;
    }
    std::vector<pid_t> pids{postmaster};
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
      std::ifstream stat(e.path() / "stat");
      std::string line;
      if (!std::getline(stat, line)) continue;
      const auto close = line.rfind(')');  // "pid (comm) state ppid ..."
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      char state = 0;
      pid_t ppid = 0;
      if (rest >> state >> ppid && ppid == postmaster) pids.push_back(static_cast<pid_t>(std::stol(e.path().filename().string())));
    }
    for (pid_t p : pids) ::kill(p, sig);
    return true;
  }

  /// Runs a PostgreSQL program (as postgres when root); false with its output in `why` on failure.
  bool run(std::vector<std::string> argv, std::string& why, const std::string& netns = {}) const {
    if (geteuid() == 0) argv.insert(argv.begin(), {"runuser", "-u", "postgres", "--"});
    if (!netns.empty()) argv.insert(argv.begin(), {"ip", "netns", "exec", netns});
    const std::string log = dir_ + "/command.log";
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::ifstream in(log);
      std::stringstream out;
      out << in.rdbuf();
      why = argv[0] + " ... " + argv.back() + " failed: " + out.str();
      return false;
    }
    return true;
  }

  std::string bin_;
  std::string dir_;
  Options options_;
  bool running_{false};
};

}  // namespace hrc::collaboration::testing
