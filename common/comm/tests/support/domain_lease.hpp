#pragma once
// Test support: DDS domain ids leased among all test processes running at once on this machine.

namespace hrc::testing {

/// Lowest and highest domain id handed out (the RTPS port mapping allows 0..232; 0 is left to users).
inline constexpr int kFirstTestDomain = 1;
inline constexpr int kLastTestDomain = 229;

/// A DDS domain id that no other process on this machine holds while this process runs, so tests
/// run in parallel (ctest -j, or two suites at once) never see each other's participants. The same
/// salt gives the same id within a process; different salts give different ids. The lease is an
/// flock(2) on <TMPDIR or /tmp>/hrc-<uid>/dds-domains/<id>.lock, released when the process exits
/// (also on SIGKILL). Throws std::runtime_error naming the directory if every id is taken.
int unique_domain_id(int salt);

}  // namespace hrc::testing
