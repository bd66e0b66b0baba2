#include "hrc/launch/plan.hpp"

#include <algorithm>
#include <set>

#include <fmt/format.h>
#include <unistd.h>

#include "hrc/launch/exit_codes.hpp"

namespace hrc::launch {

namespace fs = std::filesystem;

namespace {

bool is_executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::string quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t\n'\"\\$`;&|<>()*?!#~") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

ProcessSpec make_process(const Deployment& d, const ServiceSpec& s, const PlanOptions& o, fs::path program) {
  ProcessSpec p;
  p.name = s.name;
  p.program = std::move(program);
  p.vendor = o.dds.value_or(d.vendor_of(s));
  p.restart = s.restart;
  p.argv.push_back(s.executable);
  p.argv.insert(p.argv.end(), s.args.begin(), s.args.end());
  if (s.config) {
    p.argv.emplace_back("--config");
    p.argv.push_back(*s.config);
  }
  p.env = s.env;
  p.env["HRC_DDS"] = std::string(to_string(p.vendor));
  p.env["HRC_DOMAIN_ID"] = std::to_string(d.domain_id);
  p.env["HRC_NAMESPACE"] = d.namespace_of(s);
  p.env["HRC_DDS_PROFILE"] = d.profile;
  p.env["HRC_SERVICE_NAME"] = s.name;
  return p;
}

/// Wraps a planned process into `podman run` of the same executable, argv and HRC_* environment in
/// its own container. --network/--ipc/--pid host: the loopback-only DDS profiles, Fast DDS shared
/// memory and DDS GUIDs (made from host id + pid) behave as they do for plain processes.
ProcessSpec containerize(const Deployment& d, const ServiceSpec& s, ProcessSpec p, fs::path podman,
                         const ContainerOptions& c) {
  p.container = container_name(d.domain_id, d.namespace_of(s), s.name);
  std::vector<std::string> a{"podman"};
  for (auto& g : podman_global_args()) a.push_back(std::move(g));
  for (const char* opt : {"run", "--rm", "--replace", "--sig-proxy=true", "--network=host", "--ipc=host",
                          "--pid=host", "--ulimit=nofile=1024:1024", "--ulimit=nproc=4096:4096"})
    a.emplace_back(opt);
  a.insert(a.end(), {"--name", p.container, "--label", "org.hrc.deployment=" + d.name, "--label",
                     "org.hrc.service=" + s.name});
  for (const auto& [k, v] : p.env) a.insert(a.end(), {"--env", k + "=" + v});
  std::optional<std::string> config;
  if (s.config) {  // mounted read-only at the same absolute path, so messages name the same file
    config = (fs::path(*s.config).is_absolute() ? fs::path(*s.config) : c.working_dir / *s.config)
                 .lexically_normal()
                 .string();
    a.insert(a.end(), {"--volume", *config + ":" + *config + ":ro"});
  }
  for (const auto& vol : s.volumes) {  // a relative HOST path is relative to the launcher's directory
    const auto colon = vol.find(':');
    const fs::path host = vol.substr(0, colon);
    const auto abs = (host.is_absolute() ? host : c.working_dir / host).lexically_normal().string();
    a.insert(a.end(), {"--volume", abs + vol.substr(colon)});
  }
  p.image = s.image.value_or(c.image);
  a.push_back(p.image);
  a.push_back(s.executable);
  a.insert(a.end(), s.args.begin(), s.args.end());
  if (config) a.insert(a.end(), {"--config", *config});
  p.program = std::move(podman);
  p.argv = std::move(a);
  return p;
}

}  // namespace

std::string_view to_string(Runtime runtime) { return runtime == Runtime::Podman ? "podman" : "process"; }

std::optional<Runtime> parse_runtime(std::string_view text) {
  if (text == "process") return Runtime::Process;
  if (text == "podman") return Runtime::Podman;
  return std::nullopt;
}

std::vector<std::string> podman_global_args() { return {"--runtime", "runc", "--cgroup-manager", "cgroupfs"}; }

std::string container_name(int domain_id, const std::string& ns, const std::string& service) {
  std::string n = "hrc-d" + std::to_string(domain_id) + "-" + ns + "-" + service;
  std::replace(n.begin(), n.end(), '/', '-');
  return n;
}

std::optional<fs::path> resolve_executable(const std::string& executable, const std::optional<fs::path>& bin_dir,
                                           const std::string& path_env) {
  if (executable.find('/') != std::string::npos) {
    if (is_executable_file(executable)) return fs::absolute(executable);
    return std::nullopt;
  }
  if (bin_dir && is_executable_file(*bin_dir / executable)) return fs::absolute(*bin_dir / executable);
  std::size_t start = 0;
  while (start <= path_env.size()) {
    auto end = std::min(path_env.find(':', start), path_env.size());
    fs::path dir = end > start ? fs::path(path_env.substr(start, end - start)) : fs::path(".");
    if (is_executable_file(dir / executable)) return dir / executable;
    start = end + 1;
  }
  return std::nullopt;
}

Result<std::vector<ProcessSpec>> make_plan(const Deployment& d, const PlanOptions& o) {
  std::set<std::string> names;
  for (const auto& s : d.services) names.insert(s.name);
  for (const auto& n : o.only)
    if (!names.count(n))
      return Error{fmt::format("--only: no service '{}' in {} (services: {})", n, d.source, fmt::join(names, ", ")),
                   exit_code::kUsage};
  std::vector<ProcessSpec> plan;
  std::optional<fs::path> podman;
  if (o.runtime == Runtime::Podman) {
    podman = resolve_executable("podman", std::nullopt, o.path_env);
    if (!podman)
      return Error{"--runtime podman: podman not found in PATH (tools/install-deps installs it)",
                   exit_code::kDependencyUnavailable};
  }
  for (const auto& s : d.services) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), s.name) == o.only.end()) continue;
    if (podman) {  // the executable is inside the image: looked up there (its PATH has /opt/hrc/bin)
      plan.push_back(containerize(d, s, make_process(d, s, o, s.executable), *podman, o.container));
      continue;
    }
    auto program = resolve_executable(s.executable, o.bin_dir, o.path_env);
    if (!program)
      return Error{fmt::format("{}: service '{}': executable '{}' not found{} or in PATH", d.source, s.name,
                               s.executable, o.bin_dir ? " in --bin-dir " + o.bin_dir->string() : ""),
                   exit_code::kDependencyUnavailable};
    plan.push_back(make_process(d, s, o, *program));
  }
  return plan;
}

std::string describe_plan(const Deployment& d, const std::vector<ProcessSpec>& plan) {
  std::string out = fmt::format("deployment {} ({}): {} service(s), domain {}, profile {}\n", d.name, d.source,
                                plan.size(), d.domain_id, d.profile);
  if (!plan.empty() && !plan.front().container.empty()) out += "runtime: podman (one container per service)\n";
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const auto& p = plan[i];
    out += fmt::format("{}. {}\n", i + 1, p.name);
    if (!p.container.empty()) out += fmt::format("   container: {}\n", p.container);
    out += fmt::format("   command: {}", quote(p.program.string()));
    for (std::size_t a = 1; a < p.argv.size(); ++a) out += " " + quote(p.argv[a]);
    out += "\n   env:";
    for (const auto& [k, v] : p.env) out += fmt::format(" {}={}", k, quote(v));
    out += fmt::format("\n   restart: {}, max_restarts {} within {:g} s, backoff {}..{} ms\n",
                       to_string(p.restart.mode), p.restart.max_restarts,
                       std::chrono::duration<double>(p.restart.period).count(), p.restart.backoff_initial.count(),
                       p.restart.backoff_max.count());
  }
  return out;
}

}  // namespace hrc::launch
