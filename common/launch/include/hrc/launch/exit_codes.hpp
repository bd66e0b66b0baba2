#pragma once
/// @file exit_codes.hpp
/// Exit-code conventions shared by hrc-launch and every hrc service process.
/// The launcher reads a child's exit code with these meanings, and exits with them itself.

namespace hrc::launch::exit_code {

/// Clean exit: the work is done, or a requested stop completed.
inline constexpr int kOk = 0;
/// Runtime failure (a crash-like error after a successful start).
inline constexpr int kRuntimeFailure = 1;
/// Usage or configuration error: bad command line, invalid deployment or config file.
/// Restarting does not help; the launcher still applies the policy, the file will not change.
inline constexpr int kUsage = 2;
/// A dependency is unavailable: an executable, a device, a peer, a DDS vendor library.
inline constexpr int kDependencyUnavailable = 3;
/// Another process holds this one's role: a live process of the same service name in the same DDS
/// domain and namespace, or (collaboration) the same task instance. Restarting cannot help while
/// that one runs: under on-failure the launcher does not restart it; under always it waits as a
/// standby (see restart_policy.hpp).
inline constexpr int kConflict = 4;
/// Death by signal N is reported as 128 + N (shell convention), e.g. 137 for SIGKILL.
inline constexpr int kSignalBase = 128;

/// The exit code a shell would report for death by signal `sig`.
constexpr int from_signal(int sig) { return kSignalBase + sig; }

}  // namespace hrc::launch::exit_code
