#pragma once
/// @file deployment.hpp
/// A deployment: which services run in one cell, with which DDS vendor, domain and restart policy.
/// Parsed from YAML and validated once; every error names the file, the field path and the
/// allowed values. The reference is docs/launch.md.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hrc/launch/restart_policy.hpp"
#include "hrc/launch/result.hpp"

namespace hrc::launch {

/// DDS implementation a service process uses (passed to it as HRC_DDS).
enum class DdsVendor { FastDds, CycloneDds };

/// "fastdds" or "cyclonedds".
std::string_view to_string(DdsVendor vendor);
/// Parses "fastdds" | "cyclonedds".
std::optional<DdsVendor> parse_dds_vendor(std::string_view text);

/// One entry of `services:`.
struct ServiceSpec {
  std::string name;                    ///< unique, [a-z0-9_-]+
  std::string executable;              ///< bare name (looked up in --bin-dir, then PATH) or a path
  std::vector<std::string> args;       ///< extra arguments, in order
  std::optional<std::string> config;   ///< passed as `--config <path>`
  std::optional<DdsVendor> dds;        ///< overrides Deployment::dds
  std::optional<std::string> ns;       ///< `namespace`; overrides Deployment::ns
  RestartPolicy restart;               ///< restart, max_restarts, period_s, backoff_*_ms
  std::map<std::string, std::string> env;  ///< extra environment variables
  std::optional<std::string> image;    ///< --runtime podman: this service's image (else --image)
  std::vector<std::string> volumes;    ///< --runtime podman: "HOST:CONTAINER[:ro|rw]" bind mounts
};

/// A whole deployment file.
struct Deployment {
  std::string source;                  ///< file the deployment was read from (for messages)
  std::string name;                    ///< [a-z0-9_-]+; names the state file
  DdsVendor dds{DdsVendor::CycloneDds};
  int domain_id{0};                    ///< 0..232
  std::string ns{"hrc"};               ///< `namespace`
  std::string profile{"localhost"};    ///< DDS transport profile (deploy/dds/<vendor>_<profile>.xml)
  std::vector<ServiceSpec> services;   ///< in start order; at least one

  /// The effective vendor of a service (its override, else the deployment default).
  DdsVendor vendor_of(const ServiceSpec& s) const { return s.dds.value_or(dds); }
  /// The effective namespace of a service.
  const std::string& namespace_of(const ServiceSpec& s) const { return s.ns ? *s.ns : ns; }
};

/// Parses and validates a deployment from YAML text; `source` names it in error messages.
Result<Deployment> parse_deployment(std::string_view yaml, const std::string& source);
/// Reads, parses and validates a deployment file.
Result<Deployment> load_deployment(const std::filesystem::path& file);

}  // namespace hrc::launch
