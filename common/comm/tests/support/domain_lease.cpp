#include "domain_lease.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace hrc::testing {
namespace {

std::filesystem::path lease_dir() {
  const char* tmp = std::getenv("TMPDIR");
  auto dir = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("hrc-" + std::to_string(getuid())) / "dds-domains";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the DDS domain lease directory " + dir.string() + ": " + ec.message());
  return dir;
}

// Holds the lease on `id` for the rest of the process if no other process (or open file) has it.
bool try_lease(const std::filesystem::path& dir, int id) {
  const auto file = dir / (std::to_string(id) + ".lock");
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error("cannot open " + file.string() + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return true;  // fd stays open: the lease lasts until exit
  ::close(fd);
  return false;
}

}  // namespace

int unique_domain_id(int salt) {
  static std::mutex mutex;
  static std::map<int, int> by_salt;
  std::lock_guard lock(mutex);
  if (auto it = by_salt.find(salt); it != by_salt.end()) return it->second;
  const auto dir = lease_dir();
  constexpr int n = kLastTestDomain - kFirstTestDomain + 1;
  // Start where the pid and salt point, so concurrent processes rarely probe the same ids.
  const unsigned start = (static_cast<unsigned>(getpid()) * 31u + static_cast<unsigned>(salt)) % n;
  for (int i = 0; i < n; ++i) {
    const int id = kFirstTestDomain + static_cast<int>((start + static_cast<unsigned>(i)) % n);
    if (try_lease(dir, id)) return by_salt[salt] = id;  // ids this process holds fail flock too
  }
  throw std::runtime_error("no free DDS domain id in " + std::to_string(kFirstTestDomain) + ".." +
                           std::to_string(kLastTestDomain) + ": every one is leased under " + dir.string());
}

}  // namespace hrc::testing
