#pragma once
// Test support: a fresh directory for one test's files (deployments, state files, databases),
// removed with everything in it when the test ends, so that no run leaves files behind in /tmp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace hrc::testing {

class ScratchDir {
 public:
  /// <gtest TempDir>/hrc_<tag>_<pid>_<test name>, emptied if an earlier run left it.
  explicit ScratchDir(std::string_view tag) {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = test ? test->name() : "none";
    std::replace(name.begin(), name.end(), '/', '_');  // a parameterised test is "Name/0"
    path_ = std::filesystem::path(::testing::TempDir()) / ("hrc_" + std::string(tag) + "_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;  // never throw from a destructor; a failed removal only leaves the files
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` inside the directory.
  std::string file(std::string_view name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace hrc::testing
