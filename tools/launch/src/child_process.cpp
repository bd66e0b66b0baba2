#include "child_process.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <set>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "hrc/launch/exit_codes.hpp"

extern char** environ;

namespace hrc::launch::tool {

namespace {

int g_signal_pipe[2] = {-1, -1};

void on_signal(int sig) {
  int saved = errno;
  auto byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] auto n = ::write(g_signal_pipe[1], &byte, 1);
  errno = saved;
}

/// environ with the keys of `extra` replaced, as "K=V" strings.
std::vector<std::string> make_environment(const std::map<std::string, std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    std::string kv = *e;
    if (!extra.count(kv.substr(0, kv.find('=')))) env.push_back(std::move(kv));
  }
  for (const auto& [k, v] : extra) env.push_back(k + "=" + v);
  return env;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

[[noreturn]] void exec_child(const ProcessSpec& spec, int out_fd, char** argv, char** envp) {
  ::setpgid(0, 0);
  // A `podman run` client outliving a SIGKILLed launcher would keep its container running: SIGTERM
  // it then (it forwards the signal to the container, which stops and is removed by --rm).
  if (!spec.container.empty()) ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  for (int sig : {SIGINT, SIGTERM, SIGCHLD, SIGPIPE, SIGHUP}) ::signal(sig, SIG_DFL);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  int devnull = ::open("/dev/null", O_RDONLY);
  if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
  ::dup2(out_fd, STDOUT_FILENO);
  ::dup2(out_fd, STDERR_FILENO);
  ::execve(spec.program.c_str(), argv, envp);
  const char* msg = "hrc-launch: exec failed: ";
  [[maybe_unused]] auto a = ::write(STDERR_FILENO, msg, std::strlen(msg));
  const char* err = std::strerror(errno);
  [[maybe_unused]] auto b = ::write(STDERR_FILENO, err, std::strlen(err));
  [[maybe_unused]] auto c = ::write(STDERR_FILENO, "\n", 1);
  ::_exit(127);
}

}  // namespace

Result<Child> spawn(const ProcessSpec& spec) {
  // Everything that allocates happens before fork().
  auto env = make_environment(spec.env);
  auto args = spec.argv;
  auto envp = pointers(env);
  auto argv = pointers(args);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return Error{std::string("pipe: ") + std::strerror(errno), 1};
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return Error{std::string("fork: ") + std::strerror(errno), 1};
  }
  if (pid == 0) exec_child(spec, fds[1], argv.data(), envp.data());
  ::setpgid(pid, pid);  // also in the child: whichever runs first wins, no race with kill(-pid)
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  return Child{pid, fds[0]};
}

int run_quiet(const std::vector<std::string>& argv, int timeout_ms) {
  auto args = argv;
  auto ptrs = pointers(args);
  pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    int devnull = ::open("/dev/null", O_RDWR);
    for (int fd : {STDIN_FILENO, STDOUT_FILENO, STDERR_FILENO}) ::dup2(devnull, fd);
    ::execve(ptrs[0], ptrs.data(), environ);
    ::_exit(127);
  }
  timespec start{}, now{};
  ::clock_gettime(CLOCK_MONOTONIC, &start);
  for (;;) {
    int status = 0;
    pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFSIGNALED(status) ? exit_code::from_signal(WTERMSIG(status)) : WEXITSTATUS(status);
    if (r < 0 && errno != EINTR) return -1;
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    long elapsed_ms = (now.tv_sec - start.tv_sec) * 1000 + (now.tv_nsec - start.tv_nsec) / 1'000'000;
    if (elapsed_ms > timeout_ms) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    timespec pause{0, 20'000'000};
    ::nanosleep(&pause, nullptr);
  }
}

std::string signal_name(int sig) {
  if (const char* abbrev = ::sigabbrev_np(sig)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(sig);
}

int parse_signal(const std::string& text) {
  if (text.empty()) return 0;
  if (text.find_first_not_of("0123456789") == std::string::npos) {
    int n = std::stoi(text);
    return n > 0 && n < NSIG ? n : 0;
  }
  std::string name = text.rfind("SIG", 0) == 0 ? text.substr(3) : text;
  for (int sig = 1; sig < NSIG; ++sig)
    if (const char* abbrev = ::sigabbrev_np(sig); abbrev && name == abbrev) return sig;
  return 0;
}

Result<SignalPipe*> SignalPipe::install() {
  static SignalPipe instance;
  if (g_signal_pipe[0] >= 0) return &instance;
  if (::pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0)
    return Error{std::string("pipe: ") + std::strerror(errno), 1};
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_NOCLDSTOP;
  for (int sig : {SIGINT, SIGTERM, SIGCHLD}) ::sigaction(sig, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  return &instance;
}

int SignalPipe::read_fd() const { return g_signal_pipe[0]; }

int SignalPipe::next() {
  unsigned char byte = 0;
  return ::read(g_signal_pipe[0], &byte, 1) == 1 ? byte : 0;
}

}  // namespace hrc::launch::tool
