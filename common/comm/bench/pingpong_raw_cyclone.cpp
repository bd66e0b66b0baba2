// bench_dds_pingpong_raw_cyclone: the ping/pong benchmark straight on Cyclone DDS 0.10 with idlc types, as
// the baseline for hrc. Same type name, topic names and QoS as hrc sets (backends/cyclonedds/cyclone_qos.cpp),
// so it also interoperates with the hrc and Fast DDS programs. Domain config from CYCLONEDDS_URI
// (deploy/dds/cyclonedds_localhost.xml).
#include <dds/dds.h>

#include <functional>

#include "bench.h"
#include "bench_core.hpp"

namespace {

using Blob = hrc_bench_msg_Blob;

dds_topic_descriptor_t make_descriptor() {
  dds_topic_descriptor_t d = hrc_bench_msg_Blob_desc;
  d.m_typename = "hrc_bench::msg::dds_::Blob_";  // what hrc registers
  return d;
}
const dds_topic_descriptor_t kDesc = make_descriptor();

dds_qos_t* make_qos(bool writer) {  // as hrc's to_vendor_qos for Qos::keep_last(10).reliable()
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  if (writer) dds_qset_writer_data_lifecycle(q, false);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

struct ReaderCtx {
  std::function<void(const Blob&)> on_sample;
};

void on_data(dds_entity_t r, void* arg) {
  auto* ctx = static_cast<ReaderCtx*>(arg);
  constexpr int kBatch = 16;
  void* samples[kBatch] = {};
  dds_sample_info_t si[kBatch];
  dds_return_t n;
  while ((n = dds_take(r, samples, si, kBatch, kBatch)) > 0) {  // loaned samples
    for (dds_return_t i = 0; i < n; ++i) {
      if (si[i].valid_data) ctx->on_sample(*static_cast<const Blob*>(samples[i]));
    }
    dds_return_loan(r, samples, n);
  }
}

int matched_writer(dds_entity_t w) {
  dds_publication_matched_status_t s;
  return dds_get_publication_matched_status(w, &s) == DDS_RETCODE_OK ? static_cast<int>(s.current_count) : 0;
}
int matched_reader(dds_entity_t r) {
  dds_subscription_matched_status_t s;
  return dds_get_subscription_matched_status(r, &s) == DDS_RETCODE_OK ? static_cast<int>(s.current_count) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = hrc::bench::parse_options(argc, argv);
  const dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(opt.domain), nullptr, nullptr);
  if (pp < 0) {
    std::fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(pp));
    return 2;
  }
  const dds_entity_t t_ping = dds_create_topic(pp, &kDesc, "rt/hrc/bench/ping", nullptr, nullptr);
  const dds_entity_t t_pong = dds_create_topic(pp, &kDesc, "rt/hrc/bench/pong", nullptr, nullptr);
  if (t_ping < 0 || t_pong < 0) return 2;
  const bool ping = opt.role == "ping";
  dds_qos_t* wq = make_qos(true);
  dds_qos_t* rq = make_qos(false);
  const dds_entity_t writer = dds_create_writer(pp, ping ? t_ping : t_pong, wq, nullptr);
  if (writer < 0) return 2;
  ReaderCtx ctx;
  int rc = 0;
  if (ping) {
    hrc::bench::PingState st;
    ctx.on_sample = [&st](const Blob& b) { st.on_reply(b.seq, b.send_time_ns); };
    dds_listener_t* l = dds_create_listener(&ctx);
    dds_lset_data_available(l, on_data);
    const dds_entity_t reader = dds_create_reader(pp, t_pong, rq, l);
    dds_delete_listener(l);
    if (reader < 0) return 2;
    std::vector<std::uint8_t> payload(opt.size, 0x5a);
    Blob sample{};
    sample.payload._buffer = payload.data();
    sample.payload._length = sample.payload._maximum = static_cast<std::uint32_t>(payload.size());
    sample.payload._release = false;
    auto send = [&](std::uint64_t seq, std::int64_t t) {
      sample.seq = seq;
      sample.send_time_ns = t;
      return dds_write(writer, &sample) == DDS_RETCODE_OK;
    };
    auto ready = [&] { return matched_writer(writer) >= 1 && matched_reader(reader) >= 1; };
    rc = hrc::bench::run_ping(opt, "raw", "cyclonedds", st, send, ready);
    dds_delete(reader);  // before st goes out of scope (waits for a listener in progress)
  } else {
    hrc::bench::PongState st;
    Blob reply{};
    ctx.on_sample = [&](const Blob& b) {
      switch (st.on_sample(b.seq)) {
        case hrc::bench::PongState::Action::Echo: dds_write(writer, &b); break;  // the received sample, unchanged
        case hrc::bench::PongState::Action::Reply:
          reply.seq = st.reply_seq();
          reply.send_time_ns = st.reply_window_ns();
          dds_write(writer, &reply);
          break;
        case hrc::bench::PongState::Action::None: break;
      }
    };
    dds_listener_t* l = dds_create_listener(&ctx);
    dds_lset_data_available(l, on_data);
    const dds_entity_t reader = dds_create_reader(pp, t_ping, rq, l);
    dds_delete_listener(l);
    if (reader < 0) return 2;
    rc = hrc::bench::run_pong(opt, st, [&](std::chrono::nanoseconds t) {
      return dds_wait_for_acks(writer, t.count()) == DDS_RETCODE_OK;
    });
    dds_delete(reader);
  }
  dds_delete_qos(wq);
  dds_delete_qos(rq);
  dds_delete(pp);  // waits for listeners in progress
  return rc;
}
