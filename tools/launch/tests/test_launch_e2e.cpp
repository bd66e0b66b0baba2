// End-to-end: runs the real hrc-launch on generated deployments whose services are /bin/sh scripts.
// Every wait is a deadline on a condition (output text, state file, exit), never a fixed sleep.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hrc/launch/state_file.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Polls `cond` every 10 ms until it holds or `timeout` passes.
bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds timeout = 10s) {
  auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return cond();
}

std::string quoted(const std::string& s) {  // a YAML double-quoted scalar
  std::string out = "\"";
  for (char c : s) out += c == '"' ? "\\\"" : c == '\\' ? "\\\\" : c == '\n' ? "\\n" : std::string(1, c);
  return out + "\"";
}

/// A long-running service script: prints "<name> up", and "<name> TERM" when asked to stop.
std::string steady_script(const std::string& name) {
  return "trap 'echo " + name + " TERM; exit 0' TERM\necho " + name + " up\n"
         "while true; do sleep 5 & wait $!; done\n";
}

struct LaunchE2E : testing::Test {
  fs::path dir;
  fs::path log;
  fs::path state;
  pid_t launcher{-1};

  void SetUp() override {
    dir = fs::temp_directory_path() / ("hrc_test_launch_e2e_" + std::to_string(::getpid()) + "_" +
                                       testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    log = dir / "launch.log";
    state = dir / "state.json";
  }

  void TearDown() override {
    if (launcher > 0 && ::waitpid(launcher, nullptr, WNOHANG) == 0) {
      ::kill(launcher, SIGKILL);
      ::waitpid(launcher, nullptr, 0);
    }
    fs::remove_all(dir);
  }

  /// One `- name: ...` entry running `script` under /bin/sh -c.
  static std::string service(const std::string& name, const std::string& script, const std::string& extra = "") {
    return "  - name: " + name + "\n    executable: /bin/sh\n    args: [\"-c\", " + quoted(script) + ", \"" + name +
           "\"]\n    backoff_initial_ms: 50\n    backoff_max_ms: 200\n" + extra;
  }

  fs::path write_deployment(const std::string& services) {
    auto file = dir / "cell.yaml";
    std::ofstream(file) << "name: e2e-cell\ndds: cyclonedds\ndomain_id: 42\nprofile: localhost\nservices:\n" << services;
    return file;
  }

  /// Runs hrc-launch with `args`, stdout and stderr to `out`; returns its pid.
  static pid_t start(std::vector<std::string> args, const fs::path& out) {
    args.insert(args.begin(), HRC_LAUNCH_EXE);
    pid_t pid = ::fork();
    if (pid == 0) {
      int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  }

  /// Runs hrc-launch to completion (with a deadline); returns its exit code, -1 on timeout.
  int run(const std::vector<std::string>& args, const fs::path& out) {
    pid_t pid = start(args, out);
    return wait_exit(pid, 10s);
  }

  static int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
    int status = 0;
    if (!wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout)) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  bool log_has(const std::string& text, std::chrono::milliseconds timeout = 10s) {
    return wait_until([&] { return read_text(log).find(text) != std::string::npos; }, timeout);
  }

  std::optional<hrc::launch::ServiceState> service_state(const std::string& name) {
    auto st = hrc::launch::read_state_file(state);
    if (!st || !st->find(name)) return std::nullopt;
    return *st->find(name);
  }
};

TEST_F(LaunchE2E, RestartsKillsAndStopsInReverseOrder) {
  auto counter = (dir / "flaky.count").string();
  auto flaky = "trap 'echo flaky TERM; exit 0' TERM\n"
               "n=$(cat " + counter + " 2>/dev/null || echo 0); n=$((n+1)); echo $n > " + counter + "\n"
               "echo flaky run $n\n"
               "if [ $n -eq 1 ]; then echo flaky failing >&2; exit 1; fi\n"
               "while true; do sleep 5 & wait $!; done\n";
  auto first = "echo env $HRC_DDS $HRC_DOMAIN_ID $HRC_NAMESPACE $HRC_DDS_PROFILE $HRC_SERVICE_NAME $0 $1 $2\n" +
               steady_script("first");
  auto file = write_deployment(service("first", first, "    config: cfg.yaml\n") + service("flaky", flaky) +
                               service("last", steady_script("last")));
  launcher = start({file.string(), "--state-file", state.string(), "--grace-ms", "3000"}, log);

  // Prefixed output, HRC_* environment and --config.
  ASSERT_TRUE(log_has("[first] env cyclonedds 42 hrc localhost first first --config cfg.yaml")) << read_text(log);
  ASSERT_TRUE(log_has("[last] last up")) << read_text(log);
  // on-failure: exit 1 once, restarted after the backoff, runs again.
  ASSERT_TRUE(log_has("[flaky] flaky failing")) << read_text(log);
  ASSERT_TRUE(log_has("[launch] flaky exited with code 1 (signal none) after")) << read_text(log);
  ASSERT_TRUE(log_has("; restart 1/5 in 50 ms")) << read_text(log);
  ASSERT_TRUE(log_has("[flaky] flaky run 2")) << read_text(log);

  // --kill (SIGKILL by default) is a failure for on-failure: restart.
  ASSERT_TRUE(wait_until([&] {
    auto s = service_state("flaky");
    return s && s->status == "running" && s->pid > 0 && s->restarts == 1;
  })) << read_text(state);
  EXPECT_EQ(run({"--kill", "flaky", "--state-file", state.string()}, dir / "kill.log"), 0) << read_text(dir / "kill.log");
  EXPECT_NE(read_text(dir / "kill.log").find("sent SIGKILL to flaky"), std::string::npos);
  ASSERT_TRUE(log_has("flaky exited with code 137 (signal SIGKILL)")) << read_text(log);
  ASSERT_TRUE(log_has("; restart 2/5 in 100 ms")) << read_text(log);
  ASSERT_TRUE(log_has("[flaky] flaky run 3")) << read_text(log);
  ASSERT_TRUE(wait_until([&] { auto s = service_state("flaky"); return s && s->status == "running"; }));

  // SIGTERM: reverse start order, each prints on TERM, exit 0.
  ASSERT_EQ(::kill(launcher, SIGTERM), 0);
  EXPECT_EQ(wait_exit(launcher, 15s), 0) << read_text(log);
  launcher = -1;
  auto text = read_text(log);
  auto last = text.find("[last] last TERM"), mid = text.find("[flaky] flaky TERM"), head = text.find("[first] first TERM");
  ASSERT_NE(last, std::string::npos) << text;
  ASSERT_NE(mid, std::string::npos) << text;
  ASSERT_NE(head, std::string::npos) << text;
  EXPECT_LT(last, mid) << text;
  EXPECT_LT(mid, head) << text;
  auto final_state = hrc::launch::read_state_file(state);
  ASSERT_TRUE(final_state);
  EXPECT_FALSE(final_state->active);
  EXPECT_EQ(final_state->find("flaky")->status, "stopped");
}

/// A script that counts its runs in `counter` and is refused (exit 4, another process holds its
/// role) in runs 1..`refused`; `then` runs after that.
std::string refused_script(const std::string& name, const std::string& counter, int refused, const std::string& then) {
  return "n=$(cat " + counter + " 2>/dev/null || echo 0); n=$((n+1)); echo $n > " + counter + "\n"
         "echo " + name + " run $n\n"
         "if [ $n -le " + std::to_string(refused) + " ]; then echo " + name + " refused >&2; exit 4; fi\n" + then;
}

TEST_F(LaunchE2E, AStandbyShowsItsFirstRefusalThenSummariesThenWhatEndsIt) {
  // restart: always, backoff_max_ms 200. 'taker' is refused 3 times, then runs: its output is held
  // until it has run longer than the refused attempts, then shown from its start. 'loser' is refused
  // 5 times, then fails with exit 3: that attempt's output is shown, and its restart is a normal one.
  auto taker = refused_script("taker", (dir / "taker.count").string(), 3, steady_script("taker"));
  auto loser = refused_script("loser", (dir / "loser.count").string(), 5,
                              "if [ $n -eq 6 ]; then echo loser failing >&2; exit 3; fi\n" + steady_script("loser"));
  auto file = write_deployment(service("taker", taker, "    restart: always\n") +
                               service("loser", loser, "    restart: always\n"));
  launcher = start({file.string(), "--state-file", state.string()}, log);

  ASSERT_TRUE(log_has("[launch] taker holds its role now (it has run longer than the attempts that conflicted) after 3 "
                      "standby attempts in ")) << read_text(log);
  ASSERT_TRUE(log_has("[taker] taker up")) << read_text(log);
  ASSERT_TRUE(log_has("[loser] loser run 7")) << read_text(log);
  ASSERT_TRUE(log_has("[loser] loser up")) << read_text(log);
  ASSERT_EQ(::kill(launcher, SIGTERM), 0);
  EXPECT_EQ(wait_exit(launcher, 15s), 0) << read_text(log);
  launcher = -1;

  auto text = read_text(log);
  auto count = [&](const std::string& what) {
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  // The first refusal in full, once; the later ones only as summaries at attempts 2 and 4.
  EXPECT_EQ(count("[taker] taker refused"), 1) << text;
  EXPECT_EQ(count("[loser] loser refused"), 1) << text;
  EXPECT_EQ(count("taker exited with code 4 (signal none)"), 1) << text;
  EXPECT_EQ(count("standby, restart: always; trying again in 200 ms (further attempts are summarised)"), 2) << text;
  EXPECT_EQ(count("[launch] taker still a standby after 2 attempts in "), 1) << text;
  EXPECT_EQ(count("[launch] loser still a standby after 4 attempts in "), 1) << text;
  EXPECT_EQ(count("still a standby after 3 attempts"), 0) << text;
  EXPECT_EQ(count("[taker] taker run 2"), 0) << text;
  EXPECT_EQ(count("[loser] loser run 5"), 0) << text;
  // What ended the standby is shown from its start, in order.
  const auto taking = text.find("[launch] taker holds its role now"), taker_run = text.find("[taker] taker run 4");
  EXPECT_LT(taking, taker_run) << text;
  EXPECT_LT(taker_run, text.find("[taker] taker up")) << text;
  const auto ending = text.find("[launch] loser ended (not in a conflict) after 5 standby attempts in ");
  ASSERT_NE(ending, std::string::npos) << text;
  EXPECT_LT(ending, text.find("[loser] loser run 6")) << text;
  EXPECT_LT(text.find("[loser] loser failing"), text.find("loser exited with code 3 (signal none)")) << text;
  EXPECT_NE(text.find("loser exited with code 3 (signal none) after"), std::string::npos) << text;
  EXPECT_NE(text.find("; restart 1/5 in 50 ms"), std::string::npos) << "a normal restart after the failure\n" << text;
}

TEST_F(LaunchE2E, GivesUpKeepsOthersAndExitsNonZero) {
  auto file = write_deployment(service("broken", "echo broken; exit 1", "    max_restarts: 2\n") +
                               service("steady", steady_script("steady")));
  launcher = start({file.string(), "--state-file", state.string()}, log);
  ASSERT_TRUE(log_has("; restart 2/2 in 100 ms")) << read_text(log);
  ASSERT_TRUE(log_has("; giving up: 2 restarts within 60 s (max_restarts 2, period_s 60)")) << read_text(log);
  ASSERT_TRUE(wait_until([&] { auto s = service_state("broken"); return s && s->status == "gave-up"; }));
  auto steady = service_state("steady");
  ASSERT_TRUE(steady);
  EXPECT_EQ(steady->status, "running");
  EXPECT_EQ(::kill(steady->pid, 0), 0);
  ASSERT_EQ(::kill(launcher, SIGINT), 0);
  EXPECT_EQ(wait_exit(launcher, 10s), 1) << read_text(log);
  launcher = -1;
  EXPECT_NE(read_text(log).find("[steady] steady TERM"), std::string::npos);
}

TEST_F(LaunchE2E, GraceTimeoutEscalatesToSigkill) {
  auto file = write_deployment(service("stubborn", "trap 'echo ignoring TERM' TERM\necho stubborn up\n"
                                                   "while true; do sleep 5 & wait $!; done\n"));
  launcher = start({file.string(), "--state-file", state.string(), "--grace-ms", "200"}, log);
  ASSERT_TRUE(log_has("[stubborn] stubborn up")) << read_text(log);
  ASSERT_EQ(::kill(launcher, SIGTERM), 0);
  ASSERT_TRUE(log_has("stubborn did not stop within 200 ms; SIGKILL")) << read_text(log);
  EXPECT_EQ(wait_exit(launcher, 10s), 0) << read_text(log);
  launcher = -1;
}

TEST_F(LaunchE2E, DryRunPrintsThePlan) {
  auto file = write_deployment(service("first", "echo hi"));
  EXPECT_EQ(run({file.string(), "--dry-run", "--dds", "fastdds"}, log), 0);
  auto text = read_text(log);
  EXPECT_NE(text.find("command: /bin/sh -c 'echo hi' first"), std::string::npos) << text;
  EXPECT_NE(text.find("HRC_DDS=fastdds"), std::string::npos) << text;
  EXPECT_NE(text.find("HRC_DOMAIN_ID=42"), std::string::npos) << text;
}

TEST_F(LaunchE2E, ExitCodesForBadInput) {
  auto bad = dir / "bad.yaml";
  std::ofstream(bad) << "name: c\nservices:\n  - {name: a, executable: a, restart: sometimes}\n";
  EXPECT_EQ(run({bad.string()}, log), 2);
  EXPECT_NE(read_text(log).find("services[0].restart"), std::string::npos) << read_text(log);
  auto missing = write_deployment("  - {name: a, executable: hrc-no-such-program}\n");
  EXPECT_EQ(run({missing.string(), "--bin-dir", dir.string()}, log), 3);
  EXPECT_EQ(run({"--no-such-option"}, log), 2);
  EXPECT_EQ(run({"--kill", "a", "--state-file", (dir / "none.json").string()}, log), 3);
  EXPECT_EQ(run({"--help"}, log), 0);
}

}  // namespace
