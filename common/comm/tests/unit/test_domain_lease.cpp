// The DDS domain leases of the test support: ids are exclusive between processes, stable per salt,
// released when the holder exits, and exhaustion is a clear error.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "domain_lease.hpp"

namespace fs = std::filesystem;
using hrc::testing::kFirstTestDomain;
using hrc::testing::kLastTestDomain;
using hrc::testing::unique_domain_id;

namespace {
// Each test runs in a fresh TMPDIR, so leases of other test processes on this machine do not matter.
class DomainLease : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/hrc_lease_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ::setenv("TMPDIR", dir_.c_str(), 1);
    leases_ = dir_ / ("hrc-" + std::to_string(::getuid())) / "dds-domains";
  }
  void TearDown() override {
    for (int fd : held_) ::close(fd);
    ::unsetenv("TMPDIR");
    fs::remove_all(dir_);
  }
  // Takes the lease on `id` the way another process would (a separate open file).
  bool hold(int id) {
    fs::create_directories(leases_);
    const int fd = ::open((leases_ / (std::to_string(id) + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd < 0) return false;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      return false;
    }
    held_.push_back(fd);
    return true;
  }
  // Runs `f` in a forked child; returns its exit code.
  template <class F>
  static int in_child(F f) {
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(f());
    int st = 0;
    ::waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  fs::path dir_, leases_;
  std::vector<int> held_;
};
}  // namespace

// The salts below are distinct per test: the salt -> id map lives for the whole test process.
TEST_F(DomainLease, SameSaltSameIdOtherSaltsOtherIds) {
  const int a = unique_domain_id(1001);
  EXPECT_EQ(unique_domain_id(1001), a);
  std::set<int> ids{a};
  for (int salt = 1002; salt < 1012; ++salt) {
    const int id = unique_domain_id(salt);
    EXPECT_GE(id, kFirstTestDomain);
    EXPECT_LE(id, kLastTestDomain);
    EXPECT_TRUE(ids.insert(id).second) << "id " << id << " handed out twice";
  }
  // Every id handed out is held: another process cannot take it.
  for (int id : ids) EXPECT_FALSE(hold(id)) << id;
}

TEST_F(DomainLease, AnIdHeldElsewhereIsSkippedAndExhaustionNamesTheDirectory) {
  for (int id = kFirstTestDomain; id <= kLastTestDomain; ++id) {
    if (id == 77) continue;
    ASSERT_TRUE(hold(id)) << id;
  }
  EXPECT_EQ(unique_domain_id(2001), 77);  // the only free one, wherever the probe starts
  try {
    unique_domain_id(2002);
    FAIL() << "expected an error when every id is leased";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no free DDS domain id in 1..229"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(leases_.string()), std::string::npos) << e.what();
  }
}

TEST_F(DomainLease, LeasesAreExclusiveBetweenProcessesAndEndWithTheHolder) {
  const int mine = unique_domain_id(3001);
  // A child process never gets an id this process holds (its probe may start anywhere).
  EXPECT_EQ(in_child([&] {
              for (int salt = 0; salt < 40; ++salt)
                if (unique_domain_id(salt) == mine) return 1;
              return 0;
            }),
            0);
  // A child that leased an id and exited (here by SIGKILL) leaves it free.
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  EXPECT_EQ(in_child([&] {
              const int id = unique_domain_id(3002);
              (void)!::write(pipefd[1], &id, sizeof id);
              ::kill(::getpid(), SIGKILL);
              return 0;
            }),
            128 + SIGKILL);
  int theirs = 0;
  ASSERT_EQ(::read(pipefd[0], &theirs, sizeof theirs), static_cast<ssize_t>(sizeof theirs));
  ::close(pipefd[0]);
  ::close(pipefd[1]);
  EXPECT_NE(theirs, mine);
  EXPECT_TRUE(hold(theirs));
}
