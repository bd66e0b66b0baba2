#pragma once
// Test support: a child process with its stdout read line by line, waited on with deadlines.
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "domain_lease.hpp"  // unique_domain_id

namespace hrc::testing {

class ChildProcess {
 public:
  /// Starts argv[0] (a path) with extra environment entries "K=V" added to the current environment.
  ChildProcess(std::vector<std::string> argv, std::vector<std::string> env = {});
  ~ChildProcess();  // SIGKILLs the child if it still runs
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// Next stdout line, or nullopt at end of output or when the timeout passes (0: only what the
  /// pipe holds now, without waiting).
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  /// Reads lines until one starts with `prefix`; returns it, or nullopt on timeout / end of output.
  std::optional<std::string> wait_for_line(const std::string& prefix, std::chrono::milliseconds timeout);
  /// Reads lines until one contains `text` anywhere (a log line, after its time stamp); returns it,
  /// or nullopt on timeout / end of output.
  std::optional<std::string> wait_for_text(const std::string& text, std::chrono::milliseconds timeout);
  void kill(int sig);
  /// Exit status (WEXITSTATUS, or 128+signal), or nullopt if it is still running after the timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// Everything read so far, for failure messages.
  const std::string& transcript() const { return transcript_; }

 private:
  /// Reads lines until `wanted` holds for one; returns it, or nullopt on timeout / end of output.
  std::optional<std::string> wait_for(const std::function<bool(const std::string&)>& wanted,
                                      std::chrono::milliseconds timeout);
  pid_t pid_{-1};
  int out_fd_{-1};
  std::string buffer_;
  std::string transcript_;
  std::optional<int> status_;
};

/// Steady-clock time in ns (CLOCK_MONOTONIC: comparable across processes on one machine).
std::int64_t monotonic_ns();

}  // namespace hrc::testing
