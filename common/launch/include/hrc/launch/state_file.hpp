#pragma once
/// @file state_file.hpp
/// The launcher's state file: which pid each service has now, so that `hrc-launch --kill <service>`
/// (and `hrc kill`) can find it. Written atomically (temp file + rename) on every change.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hrc/launch/result.hpp"

namespace hrc::launch {

/// One service's entry in the state file.
struct ServiceState {
  std::string name;
  int pid{0};                ///< 0 when not running
  std::string vendor;        ///< fastdds | cyclonedds
  int restarts{0};           ///< restarts so far
  std::string status;        ///< starting | running | backoff | standby | stopping | stopped | exited | failed | conflict | gave-up
};

/// The whole state file.
struct LaunchState {
  std::string deployment;    ///< deployment name
  int launcher_pid{0};
  bool active{true};         ///< false once the launcher has exited
  std::vector<ServiceState> services;

  /// The entry of `name`, or nullptr.
  const ServiceState* find(std::string_view name) const;
};

/// Default path: `$XDG_RUNTIME_DIR/hrc/launch-<name>.json`, else `/tmp/hrc-<uid>/launch-<name>.json`.
/// @param xdg_runtime_dir value of XDG_RUNTIME_DIR, or nullptr / empty when unset
std::filesystem::path default_state_file(const std::string& deployment_name, const char* xdg_runtime_dir,
                                         unsigned uid);

std::string to_json(const LaunchState& state);
Result<LaunchState> parse_state(std::string_view json, const std::string& source);

/// Writes atomically, creating the parent directory (mode 0700) when needed.
Status write_state_file(const std::filesystem::path& file, const LaunchState& state);
Result<LaunchState> read_state_file(const std::filesystem::path& file);

}  // namespace hrc::launch
