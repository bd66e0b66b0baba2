// discover_topics() over Cyclone DDS's builtin DCPSPublication / DCPSSubscription topics. Cyclone reports
// every endpoint it discovered through SEDP, Fast DDS ones included, plus the local ones of this process.
#include "hrc/comm/discovery.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "backend_factory.hpp"
#include "hrc/comm/participant.hpp"

namespace hrc::comm {
namespace {

struct Endpoint {
  std::string topic;
  std::string type;
  bool writer{false};
};

using EndpointMap = std::map<std::string, Endpoint>;  // key: endpoint GUID bytes

Error vendor_error(const std::string& what, dds_return_t rc) {
  return make_error(ErrorCode::Unavailable, "discovery: " + what + " failed: " + dds_strretcode(rc));
}

/// Takes everything available on a builtin reader into `eps` (disposed endpoints are removed). The
/// endpoints of participant `self` (the builtin readers themselves) are skipped.
void drain(dds_entity_t reader, bool writer, const dds_guid_t& self, EndpointMap& eps) {
  constexpr std::size_t kMax = 64;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  while (true) {
    const dds_return_t n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      std::string key(reinterpret_cast<const char*>(ep->key.v), sizeof(ep->key.v));
      if (std::memcmp(ep->participant_key.v, self.v, sizeof(self.v)) == 0) continue;
      if (infos[i].instance_state != DDS_IST_ALIVE) {
        eps.erase(key);
      } else if (infos[i].valid_data && ep->topic_name && ep->type_name) {
        eps[key] = Endpoint{ep->topic_name, ep->type_name, writer};
      }
    }
    dds_return_loan(reader, samples, n);
    if (static_cast<std::size_t>(n) < kMax) break;
  }
}

std::vector<TopicInfo> group(const EndpointMap& eps) {
  std::map<std::pair<std::string, std::string>, TopicInfo> by_topic;
  for (const auto& [key, ep] : eps) {
    auto& t = by_topic[{ep.topic, ep.type}];
    t.name = ep.topic;
    t.type_name = ep.type;
    (ep.writer ? t.writers : t.readers) += 1;
  }
  std::vector<TopicInfo> out;
  for (auto& [k, t] : by_topic) out.push_back(std::move(t));
  return out;
}

/// A Cyclone participant in the configured domain; the domain (with the profile) is created if this
/// process has none yet and is never deleted (deleting it would delete other participants of the process).
Result<dds_entity_t> join(const ParticipantConfig& config) {
  auto xml = detail::load_profile_xml(Vendor::CycloneDds, config.profile);
  if (!xml) return xml.error();
  const auto domain = static_cast<dds_domainid_t>(config.domain_id);
  const dds_entity_t d = dds_create_domain(domain, xml->c_str());
  if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) return vendor_error("dds_create_domain", d);
  dds_qos_t* q = dds_create_qos();
  dds_qset_entity_name(q, (config.name + "-discovery").c_str());
  const dds_entity_t p = dds_create_participant(domain, q, nullptr);
  dds_delete_qos(q);
  if (p < 0) return vendor_error("dds_create_participant", p);
  return p;
}

/// Reads the builtin topics through participant p (whose own endpoints are left out) until `done` or
/// `duration`; deletes the readers it made, and p too when `own`.
Result<std::vector<TopicInfo>> discover_on(dds_entity_t p, bool own, std::chrono::milliseconds duration,
                                           const DiscoveryDone& done) {
  const dds_entity_t pubs = dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs = dds_create_reader(p, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  auto cleanup = [&] {
    if (own) {
      dds_delete(p);
      return;
    }
    if (pubs > 0) dds_delete(pubs);
    if (subs > 0) dds_delete(subs);
  };
  if (pubs < 0 || subs < 0) {
    cleanup();
    return vendor_error("dds_create_reader on the builtin topics", pubs < 0 ? pubs : subs);
  }
  dds_guid_t self{};
  dds_get_guid(p, &self);
  EndpointMap eps;
  const auto end = std::chrono::steady_clock::now() + duration;
  while (true) {
    drain(pubs, true, self, eps);
    drain(subs, false, self, eps);
    if (done && done(group(eps))) break;
    if (std::chrono::steady_clock::now() >= end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  cleanup();
  return group(eps);
}

}  // namespace

Result<std::vector<TopicInfo>> discover_topics(const ParticipantConfig& config, std::chrono::milliseconds duration,
                                               const DiscoveryDone& done) {
  if (config.domain_id < 0 || config.domain_id > 232) {
    return make_error(ErrorCode::InvalidArgument,
                      "dds.domain_id = " + std::to_string(config.domain_id) + " is outside 0..232");
  }
  auto part = join(config);
  if (!part) return part.error();
  return discover_on(*part, true, duration, done);
}

Result<std::vector<TopicInfo>> discover_topics(const Participant& participant, std::chrono::milliseconds duration,
                                               const DiscoveryDone& done) {
  const std::int64_t native = participant.detail_backend().native_participant();
  if (participant.vendor() != Vendor::CycloneDds || native <= 0) {
    return discover_topics(participant.config(), duration, done);
  }
  return discover_on(static_cast<dds_entity_t>(native), false, duration, done);
}

}  // namespace hrc::comm
