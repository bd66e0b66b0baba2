#pragma once
// Internal: constructors of the vendor backends (each defined in its own backend folder).
#include <memory>
#include <string>

#include "hrc/comm/detail/seam.hpp"
#include "hrc/comm/participant_config.hpp"

namespace hrc::comm::detail {

/// The vendor XML of a profile, after substitution of ${HRC_DDS_SELF_IP} and the peers list.
Result<std::string> load_profile_xml(Vendor vendor, const std::string& profile);

Result<std::unique_ptr<Backend>> make_fastdds_backend(const ParticipantConfig& cfg, const std::string& profile_xml);
Result<std::unique_ptr<Backend>> make_cyclonedds_backend(const ParticipantConfig& cfg, const std::string& profile_xml);

}  // namespace hrc::comm::detail
