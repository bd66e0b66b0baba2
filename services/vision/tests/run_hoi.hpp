#pragma once
/// @file run_hoi.hpp
/// Test helpers: run the hrc-hoi binary (HRC_HOI_BIN, set by CMake) and capture its output; check a
/// table of bad options against the errors they must give.

#include <gtest/gtest.h>

#include <cstdio>
#include <initializer_list>
#include <string>
#include <sys/wait.h>
#include <utility>

namespace hrc::vision::test {

/// Runs `hrc-hoi <args>`; returns {exit code (-1 if it did not exit normally), stdout + stderr}.
inline std::pair<int, std::string> run_hoi(const std::string& args) {
  const std::string cmd = std::string(HRC_HOI_BIN) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// A bad option and a piece of the error message it must give.
struct CliCase {
  std::string args, want;
};

/// Runs `hrc-hoi <base><case.args>` for every case: exit code 1 and `want` in the output.
inline void expect_cli_errors(const std::string& base, std::initializer_list<CliCase> cases) {
  for (const auto& c : cases) {
    const auto [code, out] = run_hoi(base + c.args);
    EXPECT_EQ(code, 1) << c.args << ": " << out;
    EXPECT_NE(out.find(c.want), std::string::npos) << c.args << ": " << out;
  }
}

}  // namespace hrc::vision::test
