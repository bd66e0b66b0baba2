#pragma once
/// @file plan.hpp
/// Turns a Deployment plus command-line overrides into the exact processes to start:
/// resolved program, argv and the HRC_* environment of each child. No processes are started here.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hrc/launch/deployment.hpp"

namespace hrc::launch {

/// Where the services run: child processes of the launcher, or one podman container each.
enum class Runtime { Process, Podman };

/// "process" or "podman".
std::string_view to_string(Runtime runtime);
/// Parses "process" | "podman".
std::optional<Runtime> parse_runtime(std::string_view text);

/// Settings of the podman runtime (docs/containers.md).
struct ContainerOptions {
  std::string image{"localhost/hrc-runtime:latest"};  ///< --image: for services without `image:`
  std::filesystem::path working_dir;                  ///< makes relative config paths absolute (mounts)
};

/// Command-line overrides of hrc-launch.
struct PlanOptions {
  std::optional<std::filesystem::path> bin_dir;  ///< searched before PATH for bare executable names
  std::string path_env;                          ///< the PATH to search (value of $PATH)
  std::optional<DdsVendor> dds;                  ///< --dds: overrides the vendor of every service
  std::vector<std::string> only;                 ///< --only: subset of services, empty = all
  Runtime runtime{Runtime::Process};             ///< --runtime
  ContainerOptions container;                    ///< used with Runtime::Podman
};

/// One child process, fully resolved.
struct ProcessSpec {
  std::string name;
  std::filesystem::path program;                 ///< resolved executable
  std::vector<std::string> argv;                 ///< argv[0] is the program as written
  std::map<std::string, std::string> env;        ///< added to the launcher's environment
  DdsVendor vendor{DdsVendor::CycloneDds};
  RestartPolicy restart;
  /// Runtime::Podman: the container's name (program is `podman run ... --name <container>`);
  /// empty for a plain process.
  std::string container;
  std::string image;  ///< Runtime::Podman: the image it runs in
};

/// The global podman options of every podman call of hrc: runc as OCI runtime, cgroupfs cgroups.
std::vector<std::string> podman_global_args();

/// The container name of a service: "hrc-d<domain>-<namespace>-<service>", '/' in the namespace as '-'.
/// Cells on different DDS domains never share a name; one launcher per name (container_lock.hpp).
std::string container_name(int domain_id, const std::string& ns, const std::string& service);

/// Finds a program: a name with a '/' is taken as a path; a bare name is searched in
/// `bin_dir`, then in each directory of `path_env`. Returns nothing when no executable file is found.
std::optional<std::filesystem::path> resolve_executable(const std::string& executable,
                                                        const std::optional<std::filesystem::path>& bin_dir,
                                                        const std::string& path_env);

/// The processes to start, in file order. Errors: unknown --only name (exit 2),
/// executable not found (exit 3; with Runtime::Podman: podman not in PATH, the service's executable
/// is looked up inside the image at run time).
Result<std::vector<ProcessSpec>> make_plan(const Deployment& deployment, const PlanOptions& options);

/// The plan as text for --dry-run: one block per process with its command and environment.
std::string describe_plan(const Deployment& deployment, const std::vector<ProcessSpec>& plan);

}  // namespace hrc::launch
