#pragma once
// Test helper: run a tool as a child process, read its output line by line with deadlines.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "domain_lease.hpp"  // hrc_test_support

namespace hrc::cli::testing {

/// A domain id leased to this test process (hrc::testing::unique_domain_id), exported as
/// HRC_DOMAIN_ID for the children too.
inline int use_unique_domain() {
  const int id = hrc::testing::unique_domain_id(0);
  setenv("HRC_DOMAIN_ID", std::to_string(id).c_str(), 1);
  return id;
}

class Child {
 public:
  /// Starts argv[0] with stdout (and stderr, if merge_stderr) on a pipe.
  explicit Child(const std::vector<std::string>& argv, bool merge_stderr = false) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], 1);
      if (merge_stderr) dup2(fds[1], 2);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) close(fd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }

  /// The next line of output, or nullopt at the deadline or at end of output.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return line;
      }
      if (eof_) return std::nullopt;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[4096];
      const ssize_t n = read(fd_, chunk, sizeof chunk);
      if (n <= 0) {
        eof_ = true;
      } else {
        buf_.append(chunk, static_cast<std::size_t>(n));
      }
    }
  }

  /// All remaining output until the child closes it (or the deadline).
  std::string read_all(std::chrono::milliseconds timeout) {
    std::string out;
    while (auto line = read_line(timeout)) out += *line + "\n";
    return out + buf_;
  }

  /// Exit code, or -1 if it did not exit in time (then it is killed).
  int wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(5000);
    }
    return -1;
  }

  void terminate() {
    if (pid_ > 0 && !exited_) kill(pid_, SIGTERM);
  }

 private:
  pid_t pid_{-1};
  int fd_{-1};
  std::string buf_;
  bool eof_{false};
  bool exited_{false};
};

}  // namespace hrc::cli::testing
