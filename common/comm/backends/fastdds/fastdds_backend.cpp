// Fast DDS 2.9 backend: one DomainParticipant, one Publisher and one Subscriber entity, topics shared
// by the writers and readers of this participant.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "../../src/backend_factory.hpp"
#include "../../src/writer_loss.hpp"
#include "fastdds_qos.hpp"
#include "fastdds_type.hpp"
#include "liveliness_ticker.hpp"

namespace hrc::comm::detail {
namespace fastdds {
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

Guid to_guid(const eprosima::fastrtps::rtps::GUID_t& g) {
  Guid out{};
  std::copy(std::begin(g.guidPrefix.value), std::end(g.guidPrefix.value), out.begin());
  std::copy(std::begin(g.entityId.value), std::end(g.entityId.value), out.begin() + 12);
  return out;
}

/// A writer's instance handle (its GUID) as the Guid of SampleInfo and LivelinessStatus.
Guid to_guid(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  Guid g{};
  for (std::size_t i = 0; i < 16; ++i) g[i] = h.value[i];
  return g;
}

SampleInfo to_info(const dds::SampleInfo& si) {
  SampleInfo out;
  out.source_timestamp_ns = static_cast<std::int64_t>(si.source_timestamp.seconds()) * 1'000'000'000 +
                            si.source_timestamp.nanosec();
  out.publication = to_guid(si.publication_handle);
  return out;
}

Error vendor_error(const std::string& what) { return make_error(ErrorCode::VendorError, "Fast DDS: " + what); }

// Cyclone DDS 0.10 treats the first HEARTBEAT it sees from a writer as "everything up to its last
// sequence number is history" and drops a fragmented sample it is still receiving. Fast DDS sends its
// first heartbeat when it matches a reader, which a Cyclone reader often receives just before it has
// matched the writer (and so ignores); the first heartbeat it then sees is one that Fast DDS piggybacks
// between the fragments of the next large sample, which is lost although acknowledged. hrc therefore
// sends a heartbeat before each sample that will be fragmented (its size is computed without
// serializing) after a Cyclone reader matched, and the ticker sends heartbeats that never interleave
// with a write (docs/dds-interop.md). The guard ends as soon as every reader has acknowledged a sample
// written after that match (a Cyclone reader acknowledges only in answer to a heartbeat it processed
// for a known writer, so its first heartbeat is behind it), and at the latest kHeartbeatWindow after
// the match (mixed-vendor matching settles within ~1 s). The extra heartbeat costs ~25 % of a large
// sample's latency, so Fast DDS readers never get it and Cyclone readers only until they are in sync.
constexpr std::size_t kFragmentedSize = 32 * 1024;
constexpr auto kHeartbeatWindow = std::chrono::seconds(5);
constexpr auto kTickWithoutLease = std::chrono::seconds(3);  // ticks every second

// Cyclone DDS starts its GUID prefixes with its RTPS vendor id (0x0110), as the RTPS spec suggests;
// Fast DDS (0x010f) does the same. A matched reader's handle is its GUID.
bool is_cyclone_endpoint(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  return h.value[0] == 0x01 && h.value[1] == 0x10;
}

class FastWriter final : public Writer, public dds::DataWriterListener {
 public:
  FastWriter(dds::Publisher* pub, const TypeOps& type, PublisherListener l, bool reliable, LivelinessTicker& ticker)
      : pub_(pub), type_(type), listener_(std::move(l)), reliable_(reliable), ticker_(ticker) {}
  ~FastWriter() override {
    if (ticking_) ticker_.remove(this);
    if (writer_) {
      writer_->set_listener(nullptr);
      pub_->delete_datawriter(writer_);
    }
  }
  void attach(dds::DataWriter* w, std::optional<std::chrono::nanoseconds> lease) {
    writer_ = w;
    if (reliable_) {
      ticking_ = true;
      ticker_.add(this, lease.value_or(kTickWithoutLease), [this] {
        std::lock_guard<std::mutex> lock(write_mutex_);
        (void)writer_->assert_liveliness();
      });
    }
  }
  Status write(const void* sample) override {
    std::lock_guard<std::mutex> lock(write_mutex_);
    const auto generation = match_generation_.load();
    if (reliable_ && heartbeat_until_.load() != 0) {  // one atomic load while no guard is active
      try {
        if (needs_heartbeat(sample, generation)) (void)writer_->assert_liveliness();
      } catch (const std::exception& e) {
        return make_error(ErrorCode::InvalidArgument, "cannot serialize " + std::string(type_.type_name) + ": " + e.what());
      }
    }
    if (!writer_->write(const_cast<void*>(sample))) return vendor_error("DataWriter::write failed");
    written_generation_ = generation;  // this sample was written while every reader of `generation` was matched
    return {};
  }
  Status dispose(const void* sample) override {
    std::lock_guard<std::mutex> lock(write_mutex_);
    const auto rc = writer_->dispose(const_cast<void*>(sample), eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
    if (rc != ReturnCode_t::RETCODE_OK) return vendor_error("DataWriter::dispose failed");
    return {};
  }
  std::int32_t matched_count() const override { return matched_.load(); }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(s.count()), static_cast<uint32_t>((timeout - s).count()));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (s.current_count_change > 0 && is_cyclone_endpoint(s.last_subscription_handle)) {
      ++match_generation_;
      heartbeat_until_.store((LivelinessTicker::Clock::now() + kHeartbeatWindow).time_since_epoch().count());
    }
    if (listener_.on_matched) listener_.on_matched({s.current_count, s.current_count_change});
  }

 private:
  // Called under write_mutex_ while a guard is set: true when `sample` will be fragmented and a Cyclone
  // reader may not yet have processed a heartbeat. Ends the guard when its time is up or every reader
  // acknowledged a sample written after the match (checked only before large samples: cheap writes stay
  // cheap).
  bool needs_heartbeat(const void* sample, std::uint64_t generation) {
    const auto until = heartbeat_until_.load();
    if (until == 0) return false;
    const bool expired = LivelinessTicker::Clock::now().time_since_epoch().count() >= until;
    if (!expired && payload_size(type_, sample) < kFragmentedSize) return false;
    if (expired ||
        (written_generation_ == generation &&
         writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0)) == ReturnCode_t::RETCODE_OK &&
         match_generation_.load() == generation)) {
      // A match counts its generation before it sets its window, so a match during this check either
      // fails the generation test or replaces `until` (and the exchange below fails).
      auto expected = until;
      heartbeat_until_.compare_exchange_strong(expected, 0);
      return false;
    }
    return true;
  }

  dds::Publisher* pub_;
  const TypeOps& type_;
  dds::DataWriter* writer_{nullptr};
  PublisherListener listener_;
  const bool reliable_;
  LivelinessTicker& ticker_;
  bool ticking_{false};
  std::mutex write_mutex_;
  std::atomic<LivelinessTicker::Clock::rep> heartbeat_until_{0};  ///< 0: no guard
  std::atomic<std::uint64_t> match_generation_{0};                  ///< Cyclone reader matches so far
  std::uint64_t written_generation_{~std::uint64_t{0}};             ///< under write_mutex_
  std::atomic<std::int32_t> matched_{0};
};

class FastReader final : public Reader, public dds::DataReaderListener {
 public:
  FastReader(dds::Subscriber* sub, const TypeOps& ops, DataCallback cb, SubscriberListener l)
      : sub_(sub), ops_(ops), on_data_(std::move(cb)), listener_(std::move(l)), scratch_(ops.create()) {}
  ~FastReader() override {
    if (reader_) {
      reader_->set_listener(nullptr);
      sub_->delete_datareader(reader_);
    }
    ops_.destroy(scratch_);
  }
  void attach(dds::DataReader* r) { reader_ = r; }

  bool take(void* sample, SampleInfo& info) override {
    dds::SampleInfo si;
    while (reader_->take_next_sample(sample, &si) == ReturnCode_t::RETCODE_OK) {
      if (si.valid_data) {
        info = to_info(si);
        return true;
      }
    }
    return false;
  }
  std::int32_t matched_count() const override { return matched_.load(); }

  void on_data_available(dds::DataReader* r) override {
    if (!on_data_) return;
    std::lock_guard<std::mutex> lock(take_mutex_);
    dds::SampleInfo si;
    while (r->take_next_sample(scratch_, &si) == ReturnCode_t::RETCODE_OK) {
      if (si.valid_data) on_data_(scratch_, to_info(si));
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (listener_.on_matched) listener_.on_matched({s.current_count, s.current_count_change});
    if (loss_.on_matched_count(s.current_count) > 0 && listener_.on_writer_lost) {
      listener_.on_writer_lost({s.current_count, 0, 0, 0, to_guid(s.last_publication_handle)});
    }
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    const LivelinessStatus st{s.alive_count, s.not_alive_count, s.alive_count_change, s.not_alive_count_change,
                              to_guid(s.last_publication_handle)};
    if (listener_.on_liveliness_changed) listener_.on_liveliness_changed(st);
    if (loss_.on_alive_count(st.alive_count) > 0 && listener_.on_writer_lost) listener_.on_writer_lost(st);
  }
  void on_requested_deadline_missed(dds::DataReader*, const dds::RequestedDeadlineMissedStatus& s) override {
    if (listener_.on_deadline_missed) listener_.on_deadline_missed(
          {static_cast<std::int32_t>(s.total_count), static_cast<std::int32_t>(s.total_count_change)});
  }

 private:
  dds::Subscriber* sub_;
  const TypeOps& ops_;
  DataCallback on_data_;
  SubscriberListener listener_;
  void* scratch_;
  std::mutex take_mutex_;
  dds::DataReader* reader_{nullptr};
  std::atomic<std::int32_t> matched_{0};
  WriterLossTracker loss_;
};

class FastBackend final : public Backend {
 public:
  ~FastBackend() override {
    ticker_.stop();
    if (participant_) {
      participant_->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  Status init(const ParticipantConfig& cfg, const std::string& xml) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    {
      static std::mutex m;
      static std::set<std::string> loaded;
      std::lock_guard<std::mutex> lock(m);
      if (!loaded.count(xml)) {
        if (factory->load_XML_profiles_string(xml.c_str(), xml.size()) != ReturnCode_t::RETCODE_OK) {
          return vendor_error("the DDS profile '" + cfg.profile + "' is not valid Fast DDS XML");
        }
        loaded.insert(xml);
      }
    }
    dds::DomainParticipantQos pqos;
    if (factory->get_participant_qos_from_profile("hrc_participant", pqos) != ReturnCode_t::RETCODE_OK) {
      return vendor_error("profile '" + cfg.profile + "' has no <participant profile_name=\"hrc_participant\">");
    }
    pqos.name(cfg.name);
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(cfg.domain_id), pqos);
    if (!participant_) return vendor_error("create_participant failed for domain " + std::to_string(cfg.domain_id));
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) return vendor_error("create_publisher/create_subscriber failed");
    return {};
  }

  Result<std::unique_ptr<Writer>> create_writer(const std::string& topic, const TypeOps& type, const Qos& qos,
                                                PublisherListener listener) override {
    auto t = topic_for(topic, type);
    if (!t) return t.error();
    auto w = std::make_unique<FastWriter>(publisher_, type, std::move(listener), qos.reliability == Reliability::Reliable,
                                          ticker_);
    auto* dw = publisher_->create_datawriter(*t, to_writer_qos(qos, publisher_->get_default_datawriter_qos()),
                                             w.get(), dds::StatusMask::publication_matched());
    if (!dw) return vendor_error("create_datawriter failed on " + topic + " (inconsistent QoS?)");
    w->attach(dw, qos.liveliness_lease);
    return std::unique_ptr<Writer>(std::move(w));
  }

  Result<std::unique_ptr<Reader>> create_reader(const std::string& topic, const TypeOps& type, const Qos& qos,
                                                DataCallback on_data, SubscriberListener listener) override {
    auto t = topic_for(topic, type);
    if (!t) return t.error();
    auto r = std::make_unique<FastReader>(subscriber_, type, std::move(on_data), std::move(listener));
    const auto mask = dds::StatusMask::data_available() << dds::StatusMask::subscription_matched()
                      << dds::StatusMask::liveliness_changed() << dds::StatusMask::requested_deadline_missed();
    auto* dr = subscriber_->create_datareader(*t, to_reader_qos(qos, subscriber_->get_default_datareader_qos()),
                                              r.get(), mask);
    if (!dr) return vendor_error("create_datareader failed on " + topic + " (inconsistent QoS?)");
    r->attach(dr);
    return std::unique_ptr<Reader>(std::move(r));
  }

  Guid guid() const override { return to_guid(participant_->guid()); }

 private:
  Result<dds::Topic*> topic_for(const std::string& name, const TypeOps& type) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string type_name(type.type_name);
    if (!participant_->find_type(type_name).get()) {
      dds::TypeSupport ts(new fastdds::HrcTopicDataType(type));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        return vendor_error("register_type failed for " + type_name);
      }
    }
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        return make_error(ErrorCode::InvalidArgument, "topic " + name + " already has type " +
                                                          it->second->get_type_name() + ", not " + type_name);
      }
      return it->second;
    }
    auto* t = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) return vendor_error("create_topic failed for " + name);
    topics_[name] = t;
    return t;
  }

  LivelinessTicker ticker_;  // destroyed last: writers unregister from it
  dds::DomainParticipant* participant_{nullptr};
  dds::Publisher* publisher_{nullptr};
  dds::Subscriber* subscriber_{nullptr};
  std::mutex mutex_;
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace fastdds

Result<std::unique_ptr<Backend>> make_fastdds_backend(const ParticipantConfig& cfg, const std::string& xml) {
  auto b = std::make_unique<fastdds::FastBackend>();
  if (auto st = b->init(cfg, xml); !st) return st.error();
  return std::unique_ptr<Backend>(std::move(b));
}

}  // namespace hrc::comm::detail
