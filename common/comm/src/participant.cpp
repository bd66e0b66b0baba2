#include "hrc/comm/participant.hpp"

#include <cstdlib>
#include <string>

#include "backend_factory.hpp"

namespace hrc {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::NotFound: return "not found";
    case ErrorCode::Timeout: return "timeout";
    case ErrorCode::Unavailable: return "unavailable";
    case ErrorCode::VendorError: return "vendor error";
    case ErrorCode::BadData: return "bad data";
    case ErrorCode::Unsupported: return "unsupported";
  }
  return "error";
}

namespace comm {

const char* to_string(Vendor v) { return v == Vendor::FastDds ? "fastdds" : "cyclonedds"; }

Result<Vendor> parse_vendor(std::string_view text) {
  if (text == "fastdds" || text == "fast" || text == "fastrtps") return Vendor::FastDds;
  if (text == "cyclonedds" || text == "cyclone") return Vendor::CycloneDds;
  return make_error(ErrorCode::InvalidArgument,
                    "DDS vendor '" + std::string(text) + "' is not one of: fastdds, cyclonedds");
}

Result<ParticipantConfig> config_from_environment(ParticipantConfig cfg) {
  if (const char* v = std::getenv("HRC_DDS"); v && *v) {
    auto vendor = parse_vendor(v);
    if (!vendor) return make_error(ErrorCode::InvalidArgument, "HRC_DDS: " + vendor.error().message);
    cfg.vendor = *vendor;
  }
  if (const char* v = std::getenv("HRC_DOMAIN_ID"); v && *v) {
    char* end = nullptr;
    const long id = std::strtol(v, &end, 10);
    if (*end != '\0' || id < 0 || id > 232) {
      return make_error(ErrorCode::InvalidArgument, std::string("HRC_DOMAIN_ID: '") + v + "' is not an integer in 0..232");
    }
    cfg.domain_id = static_cast<std::int32_t>(id);
  }
  if (const char* v = std::getenv("HRC_NAMESPACE"); v && *v) cfg.ns = v;
  if (const char* v = std::getenv("HRC_DDS_PROFILE"); v && *v) cfg.profile = v;
  return cfg;
}

Result<std::shared_ptr<Participant>> Participant::create(const ParticipantConfig& config) {
  if (config.domain_id < 0 || config.domain_id > 232) {
    return make_error(ErrorCode::InvalidArgument,
                      "dds.domain_id = " + std::to_string(config.domain_id) + " is outside 0..232");
  }
  auto xml = detail::load_profile_xml(config.vendor, config.profile);
  if (!xml) return xml.error();
  auto backend = config.vendor == Vendor::FastDds ? detail::make_fastdds_backend(config, *xml)
                                                  : detail::make_cyclonedds_backend(config, *xml);
  if (!backend) return backend.error();
  return std::shared_ptr<Participant>(new Participant(config, std::move(backend).value()));
}

Participant::Participant(ParticipantConfig config, std::unique_ptr<detail::Backend> backend)
    : config_(std::move(config)), backend_(std::move(backend)) {}

Participant::~Participant() = default;

std::string Participant::resolve_topic(std::string_view name) const {
  if (!name.empty() && name.front() == '/') return "rt" + std::string(name);
  if (config_.ns.empty()) return "rt/" + std::string(name);
  return "rt/" + config_.ns + "/" + std::string(name);
}

}  // namespace comm
}  // namespace hrc
