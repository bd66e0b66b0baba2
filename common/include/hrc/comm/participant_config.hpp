#pragma once
/// @file participant_config.hpp
/// How a process joins the cell's DDS domain. The vendor is chosen per process at launch.
#include <cstdint>
#include <string>
#include <string_view>

#include "hrc/comm/result.hpp"

namespace hrc::comm {

enum class Vendor { FastDds, CycloneDds };

/// "fastdds" or "cyclonedds".
const char* to_string(Vendor v);
/// Parses "fastdds" / "cyclonedds" (also "fast", "cyclone"); the error names the allowed values.
Result<Vendor> parse_vendor(std::string_view text);

struct ParticipantConfig {
  Vendor vendor{Vendor::CycloneDds};
  std::int32_t domain_id{0};  ///< DDS domain, 0..232
  /// Namespace of the cell: relative topic names become "rt/<ns>/<name>".
  std::string ns{"hrc"};
  /// DDS profile: "localhost" (default, nothing leaves loopback), "lan", "multihost", or a path to a
  /// vendor XML file. Named profiles live in deploy/dds/<vendor>_<name>.xml and are embedded at build time.
  std::string profile{"localhost"};
  std::string name{"hrc"};  ///< participant name, shown by tools
};

/// Defaults overridden by the environment: HRC_DDS (vendor), HRC_DOMAIN_ID, HRC_NAMESPACE, HRC_DDS_PROFILE.
/// An invalid value is an error naming the variable and the allowed range.
Result<ParticipantConfig> config_from_environment(ParticipantConfig defaults = {});

}  // namespace hrc::comm
