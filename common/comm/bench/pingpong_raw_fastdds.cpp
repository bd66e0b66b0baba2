// bench_dds_pingpong_raw_fastdds: the ping/pong benchmark straight on Fast DDS 2.9 with fastddsgen types, as
// the baseline for hrc. Same type name, topic names and QoS as hrc sets (backends/fastdds/fastdds_qos.cpp),
// so it also interoperates with the hrc and Cyclone programs. Participant from the "hrc_participant"
// profile of FASTRTPS_DEFAULT_PROFILES_FILE (deploy/dds/fastdds_localhost.xml).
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
#include <functional>

#include "bench.h"
#include "benchPubSubTypes.h"
#include "bench_core.hpp"

namespace fdds = eprosima::fastdds::dds;  // Fast DDS headers declare a global ::dds
using eprosima::fastrtps::types::ReturnCode_t;
using Blob = hrc_bench::msg::Blob;

namespace {

constexpr const char* kTypeName = "hrc_bench::msg::dds_::Blob_";  // what hrc registers

template <class EndpointQos>
void apply_common(EndpointQos& e) {  // as hrc's apply_common for Qos::keep_last(10).reliable()
  e.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  e.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  e.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  e.history().depth = 10;
  auto& rl = e.resource_limits();
  rl.max_samples_per_instance = std::max(rl.max_samples_per_instance, 10);
  if (rl.max_samples > 0) rl.max_samples = std::max(rl.max_samples, 10 * std::max(rl.max_instances, 1));
  e.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  e.data_sharing().off();
}

class WriterListener : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched.store(s.current_count);
  }
  std::atomic<int> matched{0};
};

class ReaderListener : public fdds::DataReaderListener {
 public:
  explicit ReaderListener(std::function<void(Blob&)> f) : on_sample_(std::move(f)) {}
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo si;
    while (r->take_next_sample(&scratch_, &si) == ReturnCode_t::RETCODE_OK) {
      if (si.valid_data) on_sample_(scratch_);
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched.store(s.current_count);
  }
  std::atomic<int> matched{0};

 private:
  std::function<void(Blob&)> on_sample_;
  Blob scratch_;
};

}  // namespace

int main(int argc, char** argv) {
  const auto opt = hrc::bench::parse_options(argc, argv);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // FASTRTPS_DEFAULT_PROFILES_FILE
  fdds::DomainParticipantQos pqos;
  if (factory->get_participant_qos_from_profile("hrc_participant", pqos) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "no participant profile hrc_participant (set FASTRTPS_DEFAULT_PROFILES_FILE)\n");
    return 2;
  }
  pqos.name("bench_raw_" + opt.role);
  auto* participant = factory->create_participant(static_cast<fdds::DomainId_t>(opt.domain), pqos);
  if (!participant) return 2;
  auto* type = new hrc_bench::msg::BlobPubSubType();
  type->setName(kTypeName);
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  fdds::TypeSupport ts(type);
  if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK) return 2;
  auto* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto* t_ping = participant->create_topic("rt/hrc/bench/ping", kTypeName, fdds::TOPIC_QOS_DEFAULT);
  auto* t_pong = participant->create_topic("rt/hrc/bench/pong", kTypeName, fdds::TOPIC_QOS_DEFAULT);
  const bool ping = opt.role == "ping";

  fdds::DataWriterQos wq = publisher->get_default_datawriter_qos();
  apply_common(wq);
  wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  wq.writer_data_lifecycle().autodispose_unregistered_instances = false;
  fdds::DataReaderQos rq = subscriber->get_default_datareader_qos();
  apply_common(rq);

  WriterListener wl;
  auto* writer = publisher->create_datawriter(ping ? t_ping : t_pong, wq, &wl, fdds::StatusMask::publication_matched());
  if (!writer) return 2;
  const auto rmask = fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched();
  int rc = 0;
  if (ping) {
    hrc::bench::PingState st;
    ReaderListener rl([&st](Blob& b) { st.on_reply(b.seq(), b.send_time_ns()); });
    auto* reader = subscriber->create_datareader(t_pong, rq, &rl, rmask);
    if (!reader) return 2;
    Blob sample;
    sample.payload().assign(opt.size, 0x5a);
    auto send = [&](std::uint64_t seq, std::int64_t t) {
      sample.seq(seq);
      sample.send_time_ns(t);
      return writer->write(&sample);
    };
    auto ready = [&] { return wl.matched.load() >= 1 && rl.matched.load() >= 1; };
    rc = hrc::bench::run_ping(opt, "raw", "fastdds", st, send, ready);
    reader->set_listener(nullptr);
    subscriber->delete_datareader(reader);
  } else {
    hrc::bench::PongState st;
    Blob reply;
    ReaderListener rl([&](Blob& b) {
      switch (st.on_sample(b.seq())) {
        case hrc::bench::PongState::Action::Echo: writer->write(&b); break;  // the received sample, unchanged
        case hrc::bench::PongState::Action::Reply:
          reply.seq(st.reply_seq());
          reply.send_time_ns(st.reply_window_ns());
          writer->write(&reply);
          break;
        case hrc::bench::PongState::Action::None: break;
      }
    });
    auto* reader = subscriber->create_datareader(t_ping, rq, &rl, rmask);
    if (!reader) return 2;
    rc = hrc::bench::run_pong(opt, st, [&](std::chrono::nanoseconds) {
      return writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0)) == ReturnCode_t::RETCODE_OK;
    });
    reader->set_listener(nullptr);
    subscriber->delete_datareader(reader);
  }
  writer->set_listener(nullptr);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return rc;
}
