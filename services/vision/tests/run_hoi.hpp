#pragma once
/// @file run_hoi.hpp
/// Test helper: runs the hrc-hoi binary (HRC_HOI_BIN, set by CMake) and captures its output.

#include <cstdio>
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

}  // namespace hrc::vision::test
