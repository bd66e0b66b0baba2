// bench_dds_pingpong: the ping/pong benchmark through hrc::comm (vendor from HRC_DDS, domain from HRC_DOMAIN_ID).
#include <cstdio>
#include <optional>

#include "bench_core.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc_idl/bench.hpp"

namespace comm = hrc::comm;
using Blob = hrc_bench::msg::Blob;

int main(int argc, char** argv) {
  const auto opt = hrc::bench::parse_options(argc, argv);
  auto cfg = comm::config_from_environment();
  if (!cfg) {
    std::fprintf(stderr, "%s\n", cfg.error().message.c_str());
    return 2;
  }
  cfg->name = "bench_" + opt.role;
  auto part = comm::Participant::create(*cfg);
  if (!part) {
    std::fprintf(stderr, "%s\n", part.error().message.c_str());
    return 2;
  }
  const auto qos = comm::Qos::keep_last(10).reliable();
  const bool ping = opt.role == "ping";
  auto pub = (*part)->create_publisher<Blob>(ping ? "bench/ping" : "bench/pong", qos);
  if (!pub) {
    std::fprintf(stderr, "%s\n", pub.error().message.c_str());
    return 2;
  }
  comm::Publisher<Blob>* writer = &pub.value();
  const char* vendor = comm::to_string(cfg->vendor);

  if (ping) {
    hrc::bench::PingState st;
    auto sub = (*part)->create_subscriber<Blob>("bench/pong", qos, [&st](const Blob& b, const comm::SampleInfo&) {
      st.on_reply(b.seq, b.send_time_ns);
    });
    if (!sub) {
      std::fprintf(stderr, "%s\n", sub.error().message.c_str());
      return 2;
    }
    Blob sample;
    sample.payload.assign(opt.size, 0x5a);
    auto send = [&](std::uint64_t seq, std::int64_t t) {
      sample.seq = seq;
      sample.send_time_ns = t;
      return static_cast<bool>(writer->publish(sample));
    };
    auto ready = [&] { return writer->matched_count() >= 1 && sub->matched_count() >= 1; };
    return hrc::bench::run_ping(opt, "hrc", vendor, st, send, ready);
  }

  hrc::bench::PongState st;
  Blob reply;
  auto sub = (*part)->create_subscriber<Blob>("bench/ping", qos, [&](const Blob& b, const comm::SampleInfo&) {
    switch (st.on_sample(b.seq)) {
      case hrc::bench::PongState::Action::Echo: (void)writer->publish(b); break;  // the received sample, unchanged
      case hrc::bench::PongState::Action::Reply:
        reply.seq = st.reply_seq();
        reply.send_time_ns = st.reply_window_ns();
        (void)writer->publish(reply);
        break;
      case hrc::bench::PongState::Action::None: break;
    }
  });
  if (!sub) {
    std::fprintf(stderr, "%s\n", sub.error().message.c_str());
    return 2;
  }
  return hrc::bench::run_pong(opt, st, [&](std::chrono::nanoseconds t) { return writer->wait_for_acknowledgments(t); });
}
