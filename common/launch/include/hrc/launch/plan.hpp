#pragma once
/// @file plan.hpp
/// Turns a Deployment plus command-line overrides into the exact processes to start:
/// resolved program, argv and the HRC_* environment of each child. No processes are started here.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hrc/launch/deployment.hpp"

namespace hrc::launch {

/// Command-line overrides of hrc-launch.
struct PlanOptions {
  std::optional<std::filesystem::path> bin_dir;  ///< searched before PATH for bare executable names
  std::string path_env;                          ///< the PATH to search (value of $PATH)
  std::optional<DdsVendor> dds;                  ///< --dds: overrides the vendor of every service
  std::vector<std::string> only;                 ///< --only: subset of services, empty = all
};

/// One child process, fully resolved.
struct ProcessSpec {
  std::string name;
  std::filesystem::path program;                 ///< resolved executable
  std::vector<std::string> argv;                 ///< argv[0] is the program as written
  std::map<std::string, std::string> env;        ///< added to the launcher's environment
  DdsVendor vendor{DdsVendor::CycloneDds};
  RestartPolicy restart;
};

/// Finds a program: a name with a '/' is taken as a path; a bare name is searched in
/// `bin_dir`, then in each directory of `path_env`. Returns nothing when no executable file is found.
std::optional<std::filesystem::path> resolve_executable(const std::string& executable,
                                                        const std::optional<std::filesystem::path>& bin_dir,
                                                        const std::string& path_env);

/// The processes to start, in file order. Errors: unknown --only name (exit 2),
/// executable not found (exit 3).
Result<std::vector<ProcessSpec>> make_plan(const Deployment& deployment, const PlanOptions& options);

/// The plan as text for --dry-run: one block per process with its command and environment.
std::string describe_plan(const Deployment& deployment, const std::vector<ProcessSpec>& plan);

}  // namespace hrc::launch
