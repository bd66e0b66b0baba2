// Heartbeat/Health bookkeeping of hrc-service and its LOST rule.
#include "service_monitor.hpp"

#include <algorithm>
#include <cstdio>

#include "hrc/log/logger.hpp"

namespace hrc::cli {

namespace {

/// Copies what a heartbeat says about its process into `s` (received at `t`).
void take(ServiceView& s, const hrc_system::msg::Heartbeat& hb, std::int64_t t, const comm::Guid& writer) {
  s.writer = writer;
  s.writer_lost_ns = 0;
  s.incarnation = hb.incarnation;
  s.pid = hb.pid;
  s.host = hb.host;
  s.started_ns = hb.started_ns;
  s.service_id = hb.service_id;
  s.name = hb.name;
  s.state = hb.state;
  s.seq = hb.seq;
  s.uptime_s = hb.uptime_s;
  s.last_heartbeat_ns = std::max(t, s.last_heartbeat_ns);
}

bool ended(const ServiceView& s) {
  return s.state == hrc_system::msg::ServiceState::SERVICE_FINALIZED ||
         s.state == hrc_system::msg::ServiceState::SERVICE_ERROR;
}

}  // namespace

void ServiceMonitor::on_heartbeat(const hrc_system::msg::Heartbeat& hb, const comm::SampleInfo& info,
                                  std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(m_);
  auto& s = services_[hb.service_id];
  const std::int64_t t = info.source_timestamp_ns > 0 ? info.source_timestamp_ns : now_ns;
  std::optional<ServiceView> twin;
  if (auto it = twins_.find(hb.service_id); it != twins_.end()) twin = it->second;
  if (s.incarnation == 0 || hb.incarnation == s.incarnation) {
    if (s.last_heartbeat_ns > 0 && hb.seq > s.seq && t > s.last_heartbeat_ns) {
      s.period_s = static_cast<double>(t - s.last_heartbeat_ns) * 1e-9 / static_cast<double>(hb.seq - s.seq);
    }
    take(s, hb, t, info.publication);
  } else {
    if (!twin || twin->incarnation != hb.incarnation) twin = ServiceView{};  // (a third one replaces a second)
    take(*twin, hb, t, info.publication);
  }
  settle(s, twin, now_ns);
  if (twin) twins_[hb.service_id] = *twin;
  else twins_.erase(hb.service_id);
}

void ServiceMonitor::settle(ServiceView& s, std::optional<ServiceView>& twin, std::int64_t now_ns) const {
  if (!twin) return;
  const double period_ns = s.period_s.value_or(default_period_s_) * 1e9;
  const auto silent_for = [&](const ServiceView& v, double periods) {
    return static_cast<double>(now_ns - v.last_heartbeat_ns) > periods * period_ns;
  };
  const bool twin_live = !ended(*twin) && !silent_for(*twin, 3.0);
  if (!twin_live) {  // it stopped (the later of two does so by itself)
    twin.reset();
    return;
  }
  const bool writer_lost_since = s.writer_lost_ns > 0 || (writer_lost_ns_ && *writer_lost_ns_ >= s.last_heartbeat_ns);
  const bool newer_beats = twin->last_heartbeat_ns > s.last_heartbeat_ns;
  if (twin->started_ns < s.started_ns) {
    // The other one started first, so it is the service (this tool saw the later one first), and
    // the later one its twin until it stops.
    std::swap(s.restarts, twin->restarts);
    std::swap(s, *twin);
    s.period_s.reset();
    if (ended(*twin) || silent_for(*twin, 1.5)) twin.reset();
  } else if (ended(s) || (newer_beats && (silent_for(s, 1.5) || writer_lost_since))) {
    // The old process is gone and the new one runs: a restart.
    const std::uint32_t restarts = s.restarts + 1;
    s = *twin;
    s.restarts = restarts;
    s.period_s.reset();  // not estimated across two processes
    twin.reset();
  }
}

void ServiceMonitor::on_health(const hrc_system::msg::Health& h) {
  std::lock_guard<std::mutex> lock(m_);
  auto& by_process = health_[h.service_id];
  by_process[h.incarnation] = h;
  if (by_process.size() > 4) {  // keep the newest few processes' (a restart leaves the old one's)
    auto oldest = by_process.begin();
    for (auto it = by_process.begin(); it != by_process.end(); ++it)
      if (it->second.header.stamp.sec < oldest->second.header.stamp.sec) oldest = it;
    by_process.erase(oldest);
  }
}

void ServiceMonitor::on_writer_lost(std::int32_t alive_writers, std::int64_t now_ns, const comm::Guid& writer) {
  std::lock_guard<std::mutex> lock(m_);
  if (writer == comm::Guid{}) {  // the vendor did not say which
    writer_lost_ns_ = now_ns;
    alive_after_loss_ = alive_writers;
    return;
  }
  for (auto* views : {&services_, &twins_})
    for (auto& [key, v] : *views)
      if (v.writer == writer) v.writer_lost_ns = now_ns;
}

std::vector<ServiceView> ServiceMonitor::snapshot(std::int64_t now_ns) const {
  std::lock_guard<std::mutex> lock(m_);
  std::vector<ServiceView> out;
  for (const auto& [key, s0] : services_) {
    ServiceView s = s0;
    std::optional<ServiceView> twin;
    if (auto it = twins_.find(key); it != twins_.end()) twin = it->second;
    settle(s, twin, now_ns);
    if (twin) s.twin = std::make_shared<const ServiceView>(*twin);
    // The health of the process shown (the twin's goes to the same instance).
    if (auto h = health_.find(key); h != health_.end()) {
      if (auto mine = h->second.find(s.incarnation); mine != h->second.end()) s.health = mine->second;
    }
    const double period = s.period_s.value_or(default_period_s_);
    s.age_s = static_cast<double>(now_ns - s.last_heartbeat_ns) * 1e-9;
    s.lost = s.age_s > 3.0 * period || s.writer_lost_ns > 0;
    if (writer_lost_ns_ && *writer_lost_ns_ >= s.last_heartbeat_ns) {
      const double since_loss = static_cast<double>(now_ns - *writer_lost_ns_) * 1e-9;
      s.lost = s.lost || alive_after_loss_ <= 0 || since_loss > 1.5 * period;
    }
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

std::string display_state(const ServiceView& s) {
  if (s.lost) return "LOST";
  std::string st(hrc_system::msg::to_string(s.state));
  if (st.rfind("SERVICE_", 0) == 0) st.erase(0, 8);
  return st;
}

namespace {

std::string hex(const std::array<std::uint8_t, 16>& id) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto b : id) {
    s += d[b >> 4];
    s += d[b & 15];
  }
  return s;
}

}  // namespace

nlohmann::json to_json(const ServiceView& s) {
  nlohmann::json j = {{"name", s.name},
                      {"service_id", hex(s.service_id)},
                      {"state", display_state(s)},
                      {"reported_state", hrc_system::msg::to_string(s.state)},
                      {"lost", s.lost},
                      {"seq", s.seq},
                      {"uptime_s", s.uptime_s},
                      {"pid", s.pid},
                      {"host", s.host},
                      {"started", s.started_ns > 0 ? nlohmann::json(log::iso_time(s.started_ns)) : nlohmann::json(nullptr)},
                      {"restarts", s.restarts},
                      {"age_s", s.age_s},
                      {"period_s", s.period_s ? nlohmann::json(*s.period_s) : nlohmann::json(nullptr)}};
  if (s.twin) {
    j["twin"] = {{"pid", s.twin->pid},
                 {"host", s.twin->host},
                 {"started", s.twin->started_ns > 0 ? nlohmann::json(log::iso_time(s.twin->started_ns)) : nlohmann::json(nullptr)},
                 {"reported_state", hrc_system::msg::to_string(s.twin->state)}};
  }
  if (s.health) {
    j["samples_in"] = s.health->samples_in;
    j["samples_out"] = s.health->samples_out;
    j["samples_dropped"] = s.health->samples_dropped;
    j["errors"] = s.health->error_count;
    j["cpu_percent"] = s.health->cpu_percent;
    j["rss_bytes"] = s.health->rss_bytes;
    j["last_error"] = s.health->last_error;
    j["waiting_for"] = s.health->waiting_for;
  }
  return j;
}

std::string format_table(const std::vector<ServiceView>& services, bool with_health) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %-12s %10s %9s %8s %8s  %-24s", "NAME", "STATE", "SEQ", "UPTIME_S", "AGE_S",
                "RESTARTS", "PROCESS");
  out += line;
  if (with_health) {
    std::snprintf(line, sizeof line, " %10s %10s %8s %7s  %s", "IN", "OUT", "DROPPED", "ERRORS", "LAST_ERROR");
    out += line;
  }
  out += "\n";
  for (const auto& s : services) {
    const std::string process = s.pid ? std::to_string(s.pid) + "@" + s.host : "-";
    std::snprintf(line, sizeof line, "%-24s %-12s %10llu %9u %8.1f %8u  %-24s", s.name.c_str(), display_state(s).c_str(),
                  static_cast<unsigned long long>(s.seq), s.uptime_s, s.age_s, s.restarts, process.substr(0, 24).c_str());
    out += line;
    if (with_health && s.health) {
      std::snprintf(line, sizeof line, " %10llu %10llu %8llu %7llu  %s",
                    static_cast<unsigned long long>(s.health->samples_in),
                    static_cast<unsigned long long>(s.health->samples_out),
                    static_cast<unsigned long long>(s.health->samples_dropped),
                    static_cast<unsigned long long>(s.health->error_count), s.health->last_error.c_str());
      out += line;
    } else if (with_health) {
      out += "          -          -        -       -  -";
    }
    out += "\n";
    const bool waiting = s.state == hrc_system::msg::ServiceState::SERVICE_INACTIVE ||
                         s.state == hrc_system::msg::ServiceState::SERVICE_STANDBY;
    if (s.health && waiting && !s.lost && !s.health->waiting_for.empty())
      out += "  waiting for " + s.health->waiting_for + "\n";
    if (s.twin) {
      ServiceView t = *s.twin;
      t.lost = false;
      out += "  another process under this name: " + std::to_string(t.pid) + "@" + t.host + ", started " +
             log::iso_time(t.started_ns) + ", " + display_state(t) +
             (t.state == hrc_system::msg::ServiceState::SERVICE_STANDBY ? " (a standby: it takes over when this one ends)\n"
              : t.started_ns > s.started_ns                             ? " (the later one: it stops by itself)\n"
                                                                         : "\n");
    }
  }
  return out;
}

}  // namespace hrc::cli
