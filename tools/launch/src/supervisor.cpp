#include "supervisor.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>

#include <fmt/format.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include "child_process.hpp"
#include "hrc/launch/exit_codes.hpp"

namespace hrc::launch::tool {

namespace {

using Phase = Supervised::Phase;

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Running: return "running";
    case Phase::Backoff: return "backoff";
    case Phase::Standby: return "standby";
    case Phase::Stopping: return "stopping";
    case Phase::Stopped: return "stopped";
    case Phase::Exited: return "exited";
    case Phase::Failed: return "failed";
    case Phase::Conflict: return "conflict";
    case Phase::GaveUp: return "gave-up";
  }
  return "?";
}

bool alive(const Supervised& s) { return s.phase == Phase::Running || s.phase == Phase::Stopping; }
/// Not running, but to be started again at s.deadline.
bool waiting(const Supervised& s) { return s.phase == Phase::Backoff || s.phase == Phase::Standby; }

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

void write_all(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace

Supervisor::Supervisor(const Deployment& deployment, std::vector<ProcessSpec> plan, SupervisorOptions options)
    : deployment_name_(deployment.name), options_(std::move(options)) {
  for (auto& p : plan) services_.emplace_back(std::move(p));
}

std::string Supervisor::launch_line(const std::string& line) const {
  return options_.color ? fmt::format("\033[1m[launch]\033[0m {}\n", line) : fmt::format("[launch] {}\n", line);
}

void Supervisor::log(const std::string& line) { write_all(launch_line(line)); }

void Supervisor::write_state(bool active) {
  LaunchState st{deployment_name_, static_cast<int>(::getpid()), active, {}};
  for (const auto& s : services_)
    st.services.push_back({s.spec.name, alive(s) ? static_cast<int>(s.pid) : 0, std::string(to_string(s.spec.vendor)),
                           s.tracker.total_restarts(), phase_name(s.phase)});
  if (auto ok = write_state_file(options_.state_file, st); !ok) log("warning: " + ok.error().message);
}

void Supervisor::start(Supervised& s) {
  auto now = Clock::now();
  s.stop_requested = false;
  s.killed = false;
  s.partial.clear();
  auto child = spawn(s.spec);
  s.tracker.on_start(now);
  s.started = now;
  if (!child) {  // fork/pipe failure: treat like a failed run
    log(fmt::format("cannot start {}: {}", s.spec.name, child.error().message));
    s.phase = Phase::Running;
    s.pid = 0;
    on_exit(s, exit_code::kRuntimeFailure << 8);
    return;
  }
  s.pid = child->pid;
  s.out_fd = child->out_fd;
  s.holding = s.phase == Phase::Standby && s.standby_attempts > 0;
  s.held.clear();
  s.phase = Phase::Running;
  auto line = s.spec.container.empty()
                  ? fmt::format("started {} (pid {}, dds {})", s.spec.name, s.pid, to_string(s.spec.vendor))
                  : fmt::format("started {} (pid {}, dds {}, container {})", s.spec.name, s.pid,
                                to_string(s.spec.vendor), s.spec.container);
  if (s.holding) s.held += launch_line(line);
  else log(line);
  write_state();
}

void Supervisor::emit_lines(Supervised& s, bool flush_partial) {
  static const int kColors[] = {36, 32, 33, 35, 34, 31};
  auto index = static_cast<std::size_t>(&s - services_.data());
  auto prefix = options_.color ? fmt::format("\033[{}m[{}]\033[0m ", kColors[index % 6], s.spec.name)
                               : fmt::format("[{}] ", s.spec.name);
  std::string out;
  std::size_t pos = 0;
  for (auto nl = s.partial.find('\n'); nl != std::string::npos; nl = s.partial.find('\n', pos)) {
    out += prefix + s.partial.substr(pos, nl - pos + 1);
    pos = nl + 1;
  }
  s.partial.erase(0, pos);
  if (flush_partial && !s.partial.empty()) {
    out += prefix + s.partial + "\n";
    s.partial.clear();
  }
  if (s.holding) s.held += out;
  else if (!out.empty()) write_all(out);
}

void Supervisor::release_held(Supervised& s, const std::string& why) {
  if (s.holding) {
    s.holding = false;
    log(fmt::format("{} {} after {} standby attempts in {:.0f} s; its output since it started:", s.spec.name, why,
                    s.standby_attempts, seconds(Clock::now() - s.standby_since)));
    write_all(s.held);
    s.held.clear();
  }
  s.standby_attempts = 0;  // the standby is over: a later refusal is shown in full again
  s.longest_conflict = {};
}

TimePoint Supervisor::hold_deadline(const Supervised& s) const {
  // A conflicting attempt ends within about the time the earlier ones took; one that runs clearly
  // longer holds the role.
  auto margin = std::max<Clock::duration>(std::chrono::seconds(1), s.longest_conflict / 4);
  return s.started + s.longest_conflict + margin;
}

void Supervisor::on_standby(Supervised& s, const std::string& head, const Decision& d, TimePoint now) {
  const bool first = s.standby_attempts == 0;
  if (first) s.standby_since = now;
  ++s.standby_attempts;
  s.longest_conflict = std::max(s.longest_conflict, now - s.started);
  s.holding = false;
  s.held.clear();  // the same conflict again
  s.phase = Phase::Standby;
  s.deadline = now + d.delay;
  const int n = s.standby_attempts;
  if (first) {
    log(fmt::format("{}; {}; trying again in {} ms (further attempts are summarised)", head, d.reason, d.delay.count()));
    s.standby_logged = now;
  } else if ((n & (n - 1)) == 0 || now - s.standby_logged >= std::chrono::hours(1)) {
    log(fmt::format("{} still a standby after {} attempts in {:.0f} s: another process holds its role", s.spec.name, n,
                    seconds(now - s.standby_since)));
    s.standby_logged = now;
  }
}

void Supervisor::read_output(Supervised& s, bool drain) {
  char buf[4096];
  while (s.out_fd >= 0) {
    auto n = ::read(s.out_fd, buf, sizeof buf);
    if (n > 0) {
      s.partial.append(buf, static_cast<std::size_t>(n));
      if (!drain) break;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0 || drain) {  // EOF, or the leader has exited and the pipe is empty for now
      ::close(s.out_fd);
      s.out_fd = -1;
    }
    break;
  }
  emit_lines(s, s.out_fd < 0);
}

void Supervisor::on_exit(Supervised& s, int wait_status) {
  auto now = Clock::now();
  if (s.pid > 0) ::kill(-s.pid, SIGKILL);  // leftovers of the service's process group
  read_output(s, true);
  if (!s.spec.container.empty() && WIFSIGNALED(wait_status)) remove_container(s);
  Termination how;
  how.signal = WIFSIGNALED(wait_status) ? WTERMSIG(wait_status) : 0;
  how.exit_code = how.signal ? exit_code::from_signal(how.signal) : WEXITSTATUS(wait_status);
  how.requested_stop = s.stop_requested;
  auto head = fmt::format("{} exited with code {} (signal {}) after {:.1f} s", s.spec.name, how.exit_code,
                          how.signal ? signal_name(how.signal) : "none", seconds(now - s.started));
  s.pid = 0;
  auto d = s.tracker.on_exit(how, now);
  if (d.action != Decision::Action::Standby || shutting_down_ || how.requested_stop) release_held(s, "ended (not in a conflict)");
  if (shutting_down_ || how.requested_stop) {
    s.phase = Phase::Stopped;
    log(head + "; stopped");
  } else if (d.action == Decision::Action::Restart) {
    s.phase = Phase::Backoff;
    s.deadline = now + d.delay;
    log(fmt::format("{}; restart {}/{} in {} ms", head, d.restart, s.spec.restart.max_restarts, d.delay.count()));
  } else if (d.action == Decision::Action::Standby) {
    on_standby(s, head, d, now);
  } else if (d.action == Decision::Action::GiveUp) {
    s.phase = Phase::GaveUp;
    log(fmt::format("{}; giving up: {}", head, d.reason));
  } else {
    s.phase = how.conflict() ? Phase::Conflict : how.failed() ? Phase::Failed : Phase::Exited;
    log(fmt::format("{}; not restarting ({})", head, d.reason));
  }
  write_state();
}

void Supervisor::remove_container(Supervised& s) {
  // The `podman run` client was killed (SIGKILL after the grace time, --kill, a second Ctrl-C): it
  // could not stop its container, which would keep running. Remove it before any restart.
  std::vector<std::string> argv{s.spec.program.string()};
  for (auto& g : podman_global_args()) argv.push_back(std::move(g));
  argv.insert(argv.end(), {"rm", "--force", "--time", "0", s.spec.container});
  int rc = run_quiet(argv, 30'000);
  if (rc == 0) log(fmt::format("removed container {} (its podman client was killed)", s.spec.container));
  else log(fmt::format("warning: podman rm --force {} failed (exit {})", s.spec.container, rc));
}

void Supervisor::reap() {
  for (;;) {
    int status = 0;
    pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) return;
    for (auto& s : services_)
      if (s.pid == pid && alive(s)) on_exit(s, status);
  }
}

void Supervisor::handle_signal(int sig) {
  if (sig == SIGCHLD) return reap();
  ++interrupts_;
  if (!shutting_down_) {
    auto running = std::count_if(services_.begin(), services_.end(), alive);
    log(fmt::format("received {}; stopping {} running service(s) in reverse order", signal_name(sig), running));
    shutting_down_ = true;
    for (auto& s : services_)
      if (waiting(s)) s.phase = Phase::Stopped;
    write_state();
  } else if (interrupts_ >= 2) {
    log(fmt::format("received {} again; killing all services now", signal_name(sig)));
    for (auto& s : services_)
      if (alive(s)) ::kill(-s.pid, SIGKILL);
  }
}

void Supervisor::advance_shutdown() {
  if (!shutting_down_) return;
  for (const auto& s : services_)
    if (s.phase == Phase::Stopping) return;  // one at a time, as an OTP supervisor does
  for (auto it = services_.rbegin(); it != services_.rend(); ++it) {
    if (it->phase != Phase::Running) continue;
    it->phase = Phase::Stopping;
    it->stop_requested = true;
    it->deadline = Clock::now() + options_.grace;
    log(fmt::format("stopping {} (SIGTERM, pid {})", it->spec.name, it->pid));
    ::kill(-it->pid, SIGTERM);
    write_state();
    return;
  }
}

void Supervisor::advance_timers() {
  auto now = Clock::now();
  for (auto& s : services_) {
    if (waiting(s) && now >= s.deadline) start(s);
    if (s.holding && s.phase == Phase::Running && now >= hold_deadline(s))
      release_held(s, "holds its role now (it has run longer than the attempts that conflicted)");
    if (s.phase == Phase::Stopping && !s.killed && now >= s.deadline) {
      log(fmt::format("{} did not stop within {} ms; SIGKILL", s.spec.name, options_.grace.count()));
      ::kill(-s.pid, SIGKILL);
      s.killed = true;
    }
  }
}

bool Supervisor::finished() const {
  return std::none_of(services_.begin(), services_.end(),
                      [](const Supervised& s) { return alive(s) || waiting(s); });
}

int Supervisor::poll_timeout_ms() const {
  std::optional<TimePoint> next;
  for (const auto& s : services_) {
    if (waiting(s) || (s.phase == Phase::Stopping && !s.killed))
      next = next ? std::min(*next, s.deadline) : s.deadline;
    if (s.holding && s.phase == Phase::Running) next = next ? std::min(*next, hold_deadline(s)) : hold_deadline(s);
  }
  if (!next) return -1;
  auto ms = std::chrono::ceil<Millis>(*next - Clock::now()).count();
  return static_cast<int>(std::clamp<Millis::rep>(ms, 0, 60'000));
}

int Supervisor::run() {
  auto signals = SignalPipe::install();
  if (!signals) {
    log(signals.error().message);
    return exit_code::kRuntimeFailure;
  }
  for (auto& s : services_) {
    if (shutting_down_) break;
    start(s);
    while (int sig = (*signals)->next()) handle_signal(sig);
  }
  while (!finished()) {
    advance_shutdown();
    std::vector<pollfd> fds{{(*signals)->read_fd(), POLLIN, 0}};
    std::vector<Supervised*> owners{nullptr};
    for (auto& s : services_)
      if (s.out_fd >= 0) {
        fds.push_back({s.out_fd, POLLIN, 0});
        owners.push_back(&s);
      }
    if (::poll(fds.data(), fds.size(), poll_timeout_ms()) < 0 && errno != EINTR) break;
    for (std::size_t i = 1; i < fds.size(); ++i)
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) read_output(*owners[i], false);
    while (int sig = (*signals)->next()) handle_signal(sig);
    advance_timers();
  }
  write_state(false);
  bool failed = std::any_of(services_.begin(), services_.end(), [](const Supervised& s) {
    return s.phase == Phase::GaveUp || s.phase == Phase::Failed || s.phase == Phase::Conflict;
  });
  log(fmt::format("all services done; exit {}", failed ? 1 : 0));
  return failed ? exit_code::kRuntimeFailure : exit_code::kOk;
}

}  // namespace hrc::launch::tool
