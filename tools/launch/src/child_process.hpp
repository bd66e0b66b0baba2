#pragma once
/// @file child_process.hpp
/// POSIX process plumbing of hrc-launch: spawn a service in its own process group with
/// stdout+stderr on one pipe, signal names, and a self-pipe for signal delivery.
#include <string>
#include <vector>
#include <sys/types.h>

#include "hrc/launch/plan.hpp"

namespace hrc::launch::tool {

/// A started child: its pid (also its process-group id) and the read end of its output pipe.
struct Child {
  pid_t pid{-1};
  int out_fd{-1};  ///< non-blocking, close-on-exec
};

/// Forks and execs `spec` with stdin from /dev/null, stdout and stderr on a pipe, in a new process
/// group, with spec.env added to the launcher's environment. An exec failure shows up as the
/// child's output line plus exit code 127.
Result<Child> spawn(const ProcessSpec& spec);

/// Runs argv (argv[0] a path) with stdin, stdout and stderr on /dev/null and waits for it up to
/// `timeout_ms` (then SIGKILL). Returns its exit code (128+N for signal N), or -1 when it cannot run.
/// Blocks the caller: for short podman calls (image exists, rm -f of a leftover container).
int run_quiet(const std::vector<std::string>& argv, int timeout_ms);

/// "SIGKILL" for 9; "signal 99" when unknown.
std::string signal_name(int sig);
/// Parses "KILL", "SIGKILL" or "9"; returns 0 when unknown.
int parse_signal(const std::string& text);

/// Self-pipe: async-signal-safe handlers write the signal number; the event loop polls read_fd().
class SignalPipe {
 public:
  /// Installs handlers for SIGINT, SIGTERM and SIGCHLD (and ignores SIGPIPE). Once per process.
  static Result<SignalPipe*> install();
  int read_fd() const;
  /// Next pending signal number, or 0 when none is pending.
  int next();
};

}  // namespace hrc::launch::tool
