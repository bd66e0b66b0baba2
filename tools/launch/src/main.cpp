// hrc-launch: start the services of a deployment, supervise and restart them, stop them in reverse
// order. Reference: docs/launch.md.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <unistd.h>

#include "child_process.hpp"
#include "hrc/launch/container_lock.hpp"
#include "hrc/launch/exit_codes.hpp"
#include "hrc/launch/plan.hpp"
#include "hrc/launch/state_file.hpp"
#include "supervisor.hpp"

namespace fs = std::filesystem;
using namespace hrc::launch;

namespace {

constexpr const char* kUsage = R"(usage: hrc-launch <deployment.yaml> [options]
       hrc-launch --kill <service> [--signal SIG] [--state-file F | --deployment-name N | <deployment.yaml>]

Starts the services of a deployment as child processes (or one podman container each), prefixes their output with [name],
restarts them per their restart policy and stops them in reverse order on SIGINT/SIGTERM.
A service that exits 4 (another process holds its role: its name in the DDS domain and namespace) is
not restarted under restart: on-failure, and waits as a standby under restart: always (docs/launch.md).

options:
  --bin-dir DIR          search DIR for bare executable names before PATH
                         (default: the directory of hrc-launch)
  --dds fastdds|cyclonedds  override the DDS vendor of every service
  --only a,b             start only these services
  --runtime process|podman  run each service as a child process (default) or as
                         `podman run --rm --network=host ... <image> <executable> <args>` with the
                         same HRC_* environment and its config mounted read-only (docs/containers.md)
  --image IMAGE          podman runtime: the image of services without `image:`
                         (default localhost/hrc-runtime:latest, built by `tools/hrc compose build`)
  --grace-ms N           SIGTERM -> SIGKILL delay per service when stopping (default 5000)
  --state-file F         state file (default $XDG_RUNTIME_DIR/hrc/launch-<name>.json,
                         else /tmp/hrc-<uid>/launch-<name>.json)
  --color | --no-color   colour the prefixes (default: when stdout is a terminal)
  --dry-run              print the resolved plan (commands, environment) and exit
  --kill S               send --signal (default SIGKILL) to service S of a running launcher
  --help                 this text

exit codes: 0 ok, 1 a service failed, gave up or met a conflict, 2 usage or deployment error,
            3 executable or state file not found
)";

struct Args {
  std::string deployment;
  PlanOptions plan;
  int grace_ms{5000};
  std::optional<fs::path> state_file;
  std::optional<bool> color;
  bool dry_run{false};
  std::optional<std::string> kill;
  std::string signal{"KILL"};
  std::optional<std::string> deployment_name;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// Parses argv; returns an error message for a usage error.
Result<Args> parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string opt = argv[i];
    auto value = [&]() -> Result<std::string> {
      if (i + 1 >= argc) return Error{opt + " needs a value"};
      return std::string(argv[++i]);
    };
#define HRC_VALUE(var)            \
  auto var = value();             \
  if (!var) return var.error();
    if (opt == "--help" || opt == "-h") return Error{"", 0};
    if (opt == "--dry-run") a.dry_run = true;
    else if (opt == "--color") a.color = true;
    else if (opt == "--no-color") a.color = false;
    else if (opt == "--bin-dir") { HRC_VALUE(v); a.plan.bin_dir = fs::path(*v); }
    else if (opt == "--dds") {
      HRC_VALUE(v);
      a.plan.dds = parse_dds_vendor(*v);
      if (!a.plan.dds) return Error{"--dds: '" + *v + "' is not one of fastdds | cyclonedds"};
    } else if (opt == "--only") { HRC_VALUE(v); a.plan.only = split(*v); }
    else if (opt == "--runtime") {
      HRC_VALUE(v);
      auto r = parse_runtime(*v);
      if (!r) return Error{"--runtime: '" + *v + "' is not one of process | podman"};
      a.plan.runtime = *r;
    } else if (opt == "--image") { HRC_VALUE(v); a.plan.container.image = *v; }
    else if (opt == "--grace-ms") {
      HRC_VALUE(v);
      char* end = nullptr;
      long ms = std::strtol(v->c_str(), &end, 10);
      if (*end || ms < 0 || ms > 3'600'000) return Error{"--grace-ms: '" + *v + "' is not in 0..3600000"};
      a.grace_ms = static_cast<int>(ms);
    } else if (opt == "--state-file") { HRC_VALUE(v); a.state_file = fs::path(*v); }
    else if (opt == "--kill") { HRC_VALUE(v); a.kill = *v; }
    else if (opt == "--signal") { HRC_VALUE(v); a.signal = *v; }
    else if (opt == "--deployment-name") { HRC_VALUE(v); a.deployment_name = *v; }
    else if (opt.rfind("--", 0) == 0) return Error{"unknown option " + opt};
    else if (a.deployment.empty()) a.deployment = opt;
    else return Error{"unexpected argument '" + opt + "'"};
#undef HRC_VALUE
  }
  if (a.deployment.empty() && !(a.kill && (a.state_file || a.deployment_name)))
    return Error{"missing <deployment.yaml>"};
  return a;
}

fs::path state_path(const Args& a, const std::string& name) {
  return a.state_file.value_or(default_state_file(name, std::getenv("XDG_RUNTIME_DIR"), ::getuid()));
}

int run_kill(const Args& a) {
  std::string name = a.deployment_name.value_or("");
  if (!a.state_file && name.empty()) {
    auto d = load_deployment(a.deployment);
    if (!d) return std::cerr << d.error().message << "\n", exit_code::kUsage;
    name = d->name;
  }
  int sig = hrc::launch::tool::parse_signal(a.signal);
  if (!sig) return std::cerr << "hrc-launch: --signal: unknown signal '" << a.signal << "'\n", exit_code::kUsage;
  auto st = read_state_file(state_path(a, name));
  if (!st) return std::cerr << "hrc-launch: " << st.error().message << "\n", st.error().exit_code;
  const auto* s = st->find(*a.kill);
  if (!s) return std::cerr << "hrc-launch: no service '" << *a.kill << "' in the state file\n", exit_code::kUsage;
  if (!st->active || s->pid <= 0)
    return std::cerr << "hrc-launch: " << s->name << " is not running (" << s->status << ")\n",
           exit_code::kDependencyUnavailable;
  if (::kill(s->pid, sig) != 0) return std::perror("hrc-launch: kill"), exit_code::kRuntimeFailure;
  std::cout << fmt::format("[launch] sent {} to {} (pid {})\n", hrc::launch::tool::signal_name(sig), s->name, s->pid);
  return exit_code::kOk;
}

fs::path own_directory(const char* argv0) {
  std::error_code ec;
  auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::absolute(argv0).parent_path() : exe.parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  auto args = parse_args(argc, argv);
  if (!args) {
    if (args.error().exit_code == 0) return std::cout << kUsage, exit_code::kOk;
    std::cerr << "hrc-launch: " << args.error().message << "\n\n" << kUsage;
    return exit_code::kUsage;
  }
  if (args->kill) return run_kill(*args);
  auto deployment = load_deployment(args->deployment);
  if (!deployment) return std::cerr << deployment.error().message << "\n", exit_code::kUsage;
  if (!args->plan.bin_dir) args->plan.bin_dir = own_directory(argv[0]);
  if (const char* path = std::getenv("PATH")) args->plan.path_env = path;
  args->plan.container.working_dir = fs::current_path();
  auto plan = make_plan(*deployment, args->plan);
  if (!plan) return std::cerr << "hrc-launch: " << plan.error().message << "\n", plan.error().exit_code;
  if (args->dry_run) return std::cout << describe_plan(*deployment, *plan), exit_code::kOk;
  std::set<std::string> images;  // --runtime podman: every image must exist before anything starts
  for (const auto& p : *plan)
    if (!p.image.empty() && images.insert(p.image).second) {
      std::vector<std::string> check{p.program.string()};
      for (auto& g : podman_global_args()) check.push_back(std::move(g));
      check.insert(check.end(), {"image", "exists", p.image});
      if (hrc::launch::tool::run_quiet(check, 30'000) != 0)
        return std::cerr << "hrc-launch: --runtime podman: image " << p.image << " (service " << p.name
                         << ") not found; build it with: tools/hrc compose build\n",
               exit_code::kDependencyUnavailable;
    }
  // --runtime podman: one launcher per container name (container_lock.hpp), held until we exit.
  std::vector<hrc::launch::ContainerLock> locks;
  const auto lock_dir = 
      default_state_file(deployment->name, std::getenv("XDG_RUNTIME_DIR"), ::getuid()).parent_path() / "containers";
  for (const auto& p : *plan)
    if (!p.container.empty()) {
      auto lock = hrc::launch::ContainerLock::acquire(lock_dir, p.container);
      if (!lock) return std::cerr << "hrc-launch: " << lock.error().message << "\n", lock.error().exit_code;
      locks.push_back(std::move(*lock));
    }
  hrc::launch::tool::SupervisorOptions options{Millis{args->grace_ms}, state_path(*args, deployment->name),
                                               args->color.value_or(::isatty(STDOUT_FILENO) == 1)};
  hrc::launch::tool::Supervisor supervisor(*deployment, std::move(*plan), options);
  return supervisor.run();
}
