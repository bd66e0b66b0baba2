#pragma once
/// @file container_lock.hpp
/// One launcher per container name. Container names are global to a podman store, and `podman run
/// --replace` (which clears a container left behind by a killed launcher) would silently replace the
/// container of another launcher that is still running the same cell. Each launcher therefore holds an
/// exclusive flock on `<dir>/<container>.lock` while it runs; the kernel drops it when the launcher dies,
/// however it dies, so a leftover container is still replaced.
#include <filesystem>
#include <string>

#include "hrc/launch/result.hpp"

namespace hrc::launch {

class ContainerLock {
 public:
  /// Creates `dir` if needed, locks `<dir>/<container>.lock` without waiting and writes this process's
  /// pid into it. Error (exit code 2) when another process holds it, naming the container and that
  /// process's pid; exit code 3 when the file cannot be created.
  static Result<ContainerLock> acquire(const std::filesystem::path& dir, const std::string& container);

  ContainerLock(ContainerLock&& other) noexcept;
  ContainerLock& operator=(ContainerLock&& other) noexcept;
  ContainerLock(const ContainerLock&) = delete;
  ContainerLock& operator=(const ContainerLock&) = delete;
  ~ContainerLock();  ///< releases the lock (the file stays; the next holder overwrites its pid)

  const std::filesystem::path& path() const { return path_; }

 private:
  ContainerLock(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_{-1};
  std::filesystem::path path_;
};

}  // namespace hrc::launch
