// ContainerLock: one launcher per container name, released however the holder ends.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "hrc/launch/container_lock.hpp"

namespace fs = std::filesystem;
using hrc::launch::ContainerLock;

namespace {

fs::path fresh_dir(const std::string& tag) {
  auto dir = fs::temp_directory_path() / ("hrc_test_lock_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(ContainerLock, SecondHolderIsRefusedUntilTheFirstReleases) {
  const auto dir = fresh_dir("twice");  // does not exist yet: acquire creates it
  {
    auto first = ContainerLock::acquire(dir, "hrc-d3-lab-mocap");
    ASSERT_TRUE(first) << first.error().message;
    EXPECT_EQ(first->path(), dir / "hrc-d3-lab-mocap.lock");
    EXPECT_EQ(file_text(first->path()), std::to_string(::getpid()) + "\n");

    auto second = ContainerLock::acquire(dir, "hrc-d3-lab-mocap");
    ASSERT_FALSE(second);
    EXPECT_EQ(second.error().exit_code, 2);
    const auto& msg = second.error().message;
    EXPECT_NE(msg.find("hrc-d3-lab-mocap is already run by another hrc-launch"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pid " + std::to_string(::getpid())), std::string::npos) << msg;

    auto other = ContainerLock::acquire(dir, "hrc-d4-lab-mocap");  // another domain: no clash
    EXPECT_TRUE(other);

    ContainerLock moved = std::move(*first);  // the lock moves with the object
    EXPECT_FALSE(ContainerLock::acquire(dir, "hrc-d3-lab-mocap"));
  }
  EXPECT_TRUE(ContainerLock::acquire(dir, "hrc-d3-lab-mocap"));
  fs::remove_all(dir);
}

TEST(ContainerLock, IsReleasedWhenTheHolderIsKilled) {
  const auto dir = fresh_dir("killed");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto lock = ContainerLock::acquire(dir, "hrc-d0-cell-planner");
    const char c = lock ? '1' : '0';
    (void)!::write(ready[1], &c, 1);
    for (;;) ::pause();  // holds the lock until SIGKILL
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  ASSERT_EQ(c, '1');

  auto refused = ContainerLock::acquire(dir, "hrc-d0-cell-planner");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("pid " + std::to_string(child)), std::string::npos)
      << refused.error().message;

  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);  // the kernel drops the flock with the process
  auto after = ContainerLock::acquire(dir, "hrc-d0-cell-planner");
  ASSERT_TRUE(after) << after.error().message;
  EXPECT_EQ(file_text(after->path()), std::to_string(::getpid()) + "\n");
  fs::remove_all(dir);
}

TEST(ContainerLock, UncreatableDirectoryIsDependencyUnavailable) {
  auto r = ContainerLock::acquire("/proc/hrc_no_such_dir", "hrc-d0-x-y");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().exit_code, 3);
  EXPECT_NE(r.error().message.find("/proc/hrc_no_such_dir/hrc-d0-x-y.lock"), std::string::npos) << r.error().message;
}
