// Cyclone DDS 0.10 backend: a participant in a domain created from the profile XML, topics from the
// hrc sertype, data moved as serdata (dds_write / dds_takecdr).
#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>

#include "../../src/backend_factory.hpp"
#include "../../src/writer_loss.hpp"
#include "cyclone_qos.hpp"
#include "cyclone_sertype.hpp"

namespace hrc::comm::detail {
namespace cyclonedds {

Error vendor_error(const std::string& what, dds_return_t rc) {
  return make_error(ErrorCode::VendorError, "Cyclone DDS: " + what + ": " + dds_strretcode(rc));
}

Guid to_guid(const dds_guid_t& g) {
  Guid out{};
  std::copy(std::begin(g.v), std::end(g.v), out.begin());
  return out;
}

class CycWriter final : public Writer {
 public:
  explicit CycWriter(PublisherListener l) : listener_(std::move(l)) {}
  ~CycWriter() override {
    if (writer_ > 0) dds_delete(writer_);
  }
  void attach(dds_entity_t w) { writer_ = w; }
  Status write(const void* sample) override {
    const dds_return_t rc = dds_write(writer_, sample);
    if (rc != DDS_RETCODE_OK) return vendor_error("dds_write", rc);
    return {};
  }
  Status dispose(const void* sample) override {
    // writedispose sends the full sample, so a Fast DDS reader finds the right instance (DDS-INTEROP §1.5).
    const dds_return_t rc = dds_writedispose(writer_, sample);
    if (rc != DDS_RETCODE_OK) return vendor_error("dds_writedispose", rc);
    return {};
  }
  std::int32_t matched_count() const override { return matched_.load(); }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return dds_wait_for_acks(writer_, timeout.count()) == DDS_RETCODE_OK;
  }
  static void on_matched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
    auto* self = static_cast<CycWriter*>(arg);
    self->matched_.store(static_cast<std::int32_t>(s.current_count));
    if (self->listener_.on_matched) {
      self->listener_.on_matched({static_cast<std::int32_t>(s.current_count), s.current_count_change});
    }
  }

 private:
  dds_entity_t writer_{0};
  PublisherListener listener_;
  std::atomic<std::int32_t> matched_{0};
};

class CycReader final : public Reader {
 public:
  CycReader(const TypeOps& ops, DataCallback cb, SubscriberListener l)
      : ops_(ops), on_data_(std::move(cb)), listener_(std::move(l)), scratch_(ops.create()) {}
  ~CycReader() override {
    if (reader_ > 0) dds_delete(reader_);  // waits for listeners in progress
    ops_.destroy(scratch_);
  }
  void attach(dds_entity_t r) { reader_ = r; }

  bool take(void* sample, SampleInfo& info) override {
    while (true) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si;
      if (dds_takecdr(reader_, &sd, 1, &si, DDS_ANY_STATE) <= 0) return false;
      const bool ok = si.valid_data && decode(sd, sample);
      if (ok) info = to_info(si);
      ddsi_serdata_unref(sd);
      if (ok) return true;
    }
  }
  std::int32_t matched_count() const override { return matched_.load(); }

  static void on_data(dds_entity_t r, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    if (!self->on_data_) return;
    std::lock_guard<std::mutex> lock(self->take_mutex_);
    constexpr std::uint32_t kBatch = 16;
    ddsi_serdata* sds[kBatch];
    dds_sample_info_t si[kBatch];
    dds_return_t n;
    while ((n = dds_takecdr(r, sds, kBatch, si, DDS_ANY_STATE)) > 0) {
      for (dds_return_t i = 0; i < n; ++i) {
        if (si[i].valid_data && self->decode(sds[i], self->scratch_)) self->on_data_(self->scratch_, to_info(si[i]));
        ddsi_serdata_unref(sds[i]);
      }
    }
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->matched_.store(static_cast<std::int32_t>(s.current_count));
    if (self->listener_.on_matched) {
      self->listener_.on_matched({static_cast<std::int32_t>(s.current_count), s.current_count_change});
    }
    const auto n = static_cast<std::int32_t>(s.current_count);
    if (self->loss_.on_matched_count(n) > 0 && self->listener_.on_writer_lost)
      self->listener_.on_writer_lost({n, 0, 0, 0, to_guid(s.last_publication_handle)});
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    const LivelinessStatus st{static_cast<std::int32_t>(s.alive_count), static_cast<std::int32_t>(s.not_alive_count),
                              s.alive_count_change, s.not_alive_count_change, to_guid(s.last_publication_handle)};
    if (self->listener_.on_liveliness_changed) self->listener_.on_liveliness_changed(st);
    if (self->loss_.on_alive_count(st.alive_count) > 0 && self->listener_.on_writer_lost) self->listener_.on_writer_lost(st);
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    if (self->listener_.on_deadline_missed) {
      self->listener_.on_deadline_missed({static_cast<std::int32_t>(s.total_count), s.total_count_change});
    }
  }

 private:
  /// A writer's local instance handle as the Guid of SampleInfo and LivelinessStatus (the GUID
  /// proper is looked up only when asked).
  static Guid to_guid(dds_instance_handle_t h) {
    Guid g{};
    std::memcpy(g.data(), &h, sizeof h);
    return g;
  }
  static SampleInfo to_info(const dds_sample_info_t& si) {
    SampleInfo out;
    out.source_timestamp_ns = si.source_timestamp;
    out.publication = to_guid(si.publication_handle);
    return out;
  }
  bool decode(const ddsi_serdata* sd, void* sample) const {
    const auto& s = as_hrc(sd);
    try {
      ops_.deserialize(sample, s.bytes.data(), s.size);
      return true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hrc: dropped a malformed %s sample (%u bytes): %s\n", std::string(ops_.type_name).c_str(), s.size, e.what());
      return false;
    }
  }

  const TypeOps& ops_;
  DataCallback on_data_;
  SubscriberListener listener_;
  void* scratch_;
  std::mutex take_mutex_;
  dds_entity_t reader_{0};
  std::atomic<std::int32_t> matched_{0};
  WriterLossTracker loss_;
};

class CycBackend final : public Backend {
 public:
  ~CycBackend() override {
    if (participant_ > 0) dds_delete(participant_);
  }

  Status init(const ParticipantConfig& cfg, const std::string& xml) {
    const auto domain = static_cast<dds_domainid_t>(cfg.domain_id);
    {
      // One domain (with its config) per domain id and process; later participants share it.
      static std::mutex m;
      static std::map<dds_domainid_t, dds_entity_t> domains;
      std::lock_guard<std::mutex> lock(m);
      if (!domains.count(domain)) {
        const dds_entity_t d = dds_create_domain(domain, xml.c_str());
        if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
          return vendor_error("the DDS profile '" + cfg.profile + "' was rejected (dds_create_domain)", d);
        }
        domains[domain] = d;
      }
    }
    dds_qos_t* q = dds_create_qos();
    dds_qset_entity_name(q, cfg.name.c_str());
    participant_ = dds_create_participant(domain, q, nullptr);
    dds_delete_qos(q);
    if (participant_ < 0) return vendor_error("dds_create_participant", participant_);
    return {};
  }

  Result<std::unique_ptr<Writer>> create_writer(const std::string& topic, const TypeOps& type, const Qos& qos,
                                                PublisherListener listener) override {
    auto t = topic_for(topic, type);
    if (!t) return t.error();
    auto w = std::make_unique<CycWriter>(std::move(listener));
    dds_listener_t* l = dds_create_listener(w.get());
    dds_lset_publication_matched(l, &CycWriter::on_matched);
    const auto vq = to_vendor_qos(qos, true);
    const dds_entity_t dw = dds_create_writer(participant_, *t, vq.get(), l);
    dds_delete_listener(l);
    if (dw < 0) return vendor_error("dds_create_writer on " + topic, dw);
    w->attach(dw);
    return std::unique_ptr<Writer>(std::move(w));
  }

  Result<std::unique_ptr<Reader>> create_reader(const std::string& topic, const TypeOps& type, const Qos& qos,
                                                DataCallback on_data, SubscriberListener listener) override {
    auto t = topic_for(topic, type);
    if (!t) return t.error();
    const bool has_cb = static_cast<bool>(on_data);
    auto r = std::make_unique<CycReader>(type, std::move(on_data), std::move(listener));
    dds_listener_t* l = dds_create_listener(r.get());
    if (has_cb) dds_lset_data_available(l, &CycReader::on_data);
    dds_lset_subscription_matched(l, &CycReader::on_matched);
    dds_lset_liveliness_changed(l, &CycReader::on_liveliness);
    dds_lset_requested_deadline_missed(l, &CycReader::on_deadline);
    const auto vq = to_vendor_qos(qos, false);
    const dds_entity_t dr = dds_create_reader(participant_, *t, vq.get(), l);
    dds_delete_listener(l);
    if (dr < 0) return vendor_error("dds_create_reader on " + topic, dr);
    r->attach(dr);
    return std::unique_ptr<Reader>(std::move(r));
  }

  std::int64_t native_participant() const override { return participant_; }

  Guid guid() const override {
    dds_guid_t g;
    dds_get_guid(participant_, &g);
    return to_guid(g);
  }

 private:
  Result<dds_entity_t> topic_for(const std::string& name, const TypeOps& type) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string type_name(type.type_name);
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second.second != type_name) {
        return make_error(ErrorCode::InvalidArgument,
                          "topic " + name + " already has type " + it->second.second + ", not " + type_name);
      }
      return it->second.first;
    }
    ddsi_sertype* st = make_sertype(type);
    const dds_entity_t t = dds_create_topic_sertype(participant_, name.c_str(), &st, nullptr, nullptr, nullptr);
    if (t < 0) {
      ddsi_sertype_unref(st);
      return vendor_error("dds_create_topic_sertype for " + name + " (type " + std::string(type.type_name) + ")", t);
    }
    topics_[name] = {t, type_name};
    return t;
  }

  dds_entity_t participant_{0};
  std::mutex mutex_;
  std::map<std::string, std::pair<dds_entity_t, std::string>> topics_;
};

}  // namespace cyclonedds

Result<std::unique_ptr<Backend>> make_cyclonedds_backend(const ParticipantConfig& cfg, const std::string& xml) {
  auto b = std::make_unique<cyclonedds::CycBackend>();
  if (auto st = b->init(cfg, xml); !st) return st.error();
  return std::unique_ptr<Backend>(std::move(b));
}

}  // namespace hrc::comm::detail
