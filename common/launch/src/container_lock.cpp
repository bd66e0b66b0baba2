#include "hrc/launch/container_lock.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

#include "hrc/launch/exit_codes.hpp"

namespace hrc::launch {
namespace fs = std::filesystem;

namespace {
std::string read_pid(int fd) {
  char buf[32] = {};
  const auto n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}
}  // namespace

Result<ContainerLock> ContainerLock::acquire(const fs::path& dir, const std::string& container) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path path = dir / (container + ".lock");
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    return Error{fmt::format("cannot create the container lock {}: {}", path.string(), std::strerror(errno)),
                 exit_code::kDependencyUnavailable};
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = read_pid(fd);
    ::close(fd);
    if (err == EWOULDBLOCK)
      return Error{fmt::format("container {} is already run by another hrc-launch (pid {}, lock {}); stop that "
                               "launcher first, or give this cell another namespace or domain_id",
                               container, holder, path.string()),
                   exit_code::kUsage};
    return Error{fmt::format("cannot lock {}: {}", path.string(), std::strerror(err)),
                 exit_code::kDependencyUnavailable};
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    ::close(fd);
    return Error{fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)),
                 exit_code::kDependencyUnavailable};
  }
  return ContainerLock(fd, path);
}

ContainerLock::ContainerLock(ContainerLock&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) {
  other.fd_ = -1;
}

ContainerLock& ContainerLock::operator=(ContainerLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    other.fd_ = -1;
  }
  return *this;
}

ContainerLock::~ContainerLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace hrc::launch
