// One side of a cross-vendor interop check, run as its own process by the interop and kill tests.
// The vendor comes from HRC_DDS (or --dds); every role prints machine-readable lines on stdout.
//
//   matrix-pub / matrix-sub   every topic type of the cell in three sample shapes, plus N reliable samples
//   latched-pub / latched-sub transient-local late joiner: keep-last-5 history and keyed last values
//   alive-pub / watch-sub     a 20 Hz stream and a watcher that reports when its writer is lost
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"

namespace {

using namespace std::chrono_literals;
using hrc::comm::Participant;
using hrc::comm::Qos;
using hrc::idl::testing::SampleShape;
using Blob = hrc_bench::msg::Blob;
using Keyed = hrc_robot::msg::JointState;  // keyed by robot id

constexpr SampleShape kShapes[] = {SampleShape::Empty, SampleShape::Typical, SampleShape::MaxBound};

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void say(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

Qos matrix_qos() { return Qos::keep_all().reliable(); }

// Mixed-vendor matching is one-sided for up to ~1 s (DDS-INTEROP §2): the writer may see the match
// before the reader does, and a volatile reader ignores what was written before it matched. So the
// subscriber announces "go" (transient local) once all of its readers have matched, and the publisher
// waits for it: a two-sided handshake.
Qos go_qos() { return hrc::comm::qos::state_latched(1); }

// --- matrix -------------------------------------------------------------------------------------
struct TypeCheck {
  std::string name;
  std::size_t expected{3};
  std::mutex m;
  std::size_t received{0};
  std::string failure;
};

template <class T>
std::string topic_of() {
  std::string n(hrc::comm::TypeSupport<T>::idl_name);
  for (auto& c : n) if (c == ':') c = '_';
  return "interop/" + n;
}

// HRC_PEER_ONLY=<substring> restricts the matrix to matching type names (for diagnosis).
template <class T>
bool selected() {
  const char* only = std::getenv("HRC_PEER_ONLY");
  return !only || std::string(hrc::comm::TypeSupport<T>::idl_name).find(only) != std::string::npos;
}

int matrix_pub(Participant& p, int n_stream) {
  std::vector<std::function<bool()>> publish_all;
  std::vector<std::function<int()>> matched;
  std::vector<std::shared_ptr<void>> keep;
#define HRC_MAKE_PUB(T)                                                                  \
  if (selected<T>()) {                                                                   \
    auto pub = std::make_shared<hrc::comm::Publisher<T>>(                                \
        std::move(p.create_publisher<T>(topic_of<T>(), matrix_qos()).value()));           \
    keep.push_back(pub);                                                                 \
    matched.push_back([pub] { return pub->matched_count(); });                          \
    publish_all.push_back([pub] {                                                        \
      for (std::size_t i = 0; i < 3; ++i)                                       \
        if (!pub->publish(hrc::idl::testing::make_sample<T>(kShapes[i]))) return false;  \
      return pub->wait_for_acknowledgments(10s);                                         \
    });                                                                                  \
  }
  HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_MAKE_PUB)
#undef HRC_MAKE_PUB
  auto stream = p.create_publisher<Blob>("interop/stream", matrix_qos()).value();
  std::atomic<bool> acked{false}, go{false};
  auto ack = p.create_subscriber<Blob>("interop/ack", matrix_qos(),
                                       [&](const Blob&, const hrc::comm::SampleInfo&) { acked = true; }).value();
  auto go_sub = p.create_subscriber<Blob>("interop/go", go_qos(),
                                          [&](const Blob&, const hrc::comm::SampleInfo&) { go = true; }).value();
  const bool all_matched = hrc::comm::wait_until(
      [&] {
        for (auto& m : matched) if (m() < 1) return false;
        return stream.matched_count() >= 1;
      },
      20s);
  if (!all_matched) {
    say("ERROR not all writers matched within 20 s");
    return 3;
  }
  say("MATCHED " + std::to_string(matched.size()));
  if (!hrc::comm::wait_until([&] { return go.load(); }, 20s)) {
    say("ERROR the subscriber did not report its readers matched within 20 s");
    return 3;
  }
  // The reliable stream first, then every type in its three shapes: the large shapes are the first
  // fragmented samples of their writers, the case of Cyclone's first-heartbeat defect that the Fast DDS
  // backend works around (docs/dds-interop.md).
  Blob b;
  for (int i = 0; i < n_stream; ++i) {
    b.seq = static_cast<std::uint64_t>(i);
    b.payload.assign(static_cast<std::size_t>(64 + (i % 7) * 100), static_cast<std::uint8_t>(i));
    if (!stream.publish(b)) return 4;
  }
  if (!stream.wait_for_acknowledgments(20s)) say("WARN stream not acknowledged within 20 s");
  for (auto& f : publish_all) {
    if (!f()) {
      say("ERROR publish failed");
      return 4;
    }
  }
  say("PUBLISHED");
  if (!hrc::comm::wait_until([&] { return acked.load(); }, 30s)) {
    say("ERROR no ack from the subscriber within 30 s");
    return 5;
  }
  say("ACKED");
  return 0;
}

int matrix_sub(Participant& p, int n_stream) {
  std::vector<std::shared_ptr<TypeCheck>> checks;
  std::vector<std::shared_ptr<void>> keep;
  std::vector<std::function<int()>> matched;
#define HRC_MAKE_SUB(T)                                                                              \
  if (selected<T>()) {                                                                               \
    auto c = std::make_shared<TypeCheck>();                                                          \
    c->name = std::string(hrc::comm::TypeSupport<T>::idl_name);                                     \
    checks.push_back(c);                                                                             \
    auto sub = std::make_shared<hrc::comm::Subscriber<T>>(std::move(                                 \
        p.create_subscriber<T>(topic_of<T>(), matrix_qos(), [c](const T& m, const hrc::comm::SampleInfo&) { \
           std::lock_guard<std::mutex> lock(c->m);                                                   \
           if (c->received < 3 && !(m == hrc::idl::testing::make_sample<T>(kShapes[c->received])) && c->failure.empty()) \
             c->failure = "shape " + std::to_string(c->received) + " differs after the trip";        \
           ++c->received;                                                                            \
         }).value()));                                                                               \
    keep.push_back(sub);                                                                             \
    matched.push_back([sub] { return sub->matched_count(); });                                      \
  }
  HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_MAKE_SUB)
#undef HRC_MAKE_SUB
  std::mutex sm;
  std::vector<std::uint64_t> seqs;
  bool payload_ok = true;
  auto stream = p.create_subscriber<Blob>("interop/stream", matrix_qos(), [&](const Blob& b, const hrc::comm::SampleInfo&) {
    std::lock_guard<std::mutex> lock(sm);
    seqs.push_back(b.seq);
    const auto i = static_cast<int>(b.seq);
    if (b.payload != std::vector<std::uint8_t>(static_cast<std::size_t>(64 + (i % 7) * 100), static_cast<std::uint8_t>(i)))
      payload_ok = false;
  }).value();
  auto ack = p.create_publisher<Blob>("interop/ack", matrix_qos()).value();
  auto go = p.create_publisher<Blob>("interop/go", go_qos()).value();
  say("READY");
  if (!hrc::comm::wait_until(
          [&] {
            for (auto& m : matched) if (m() < 1) return false;
            return stream.matched_count() >= 1;
          },
          30s)) {
    say("DONE ok=0 (readers not matched within 30 s)");
    return 3;
  }
  (void)go.publish(Blob{});
  const bool complete = hrc::comm::wait_until(
      [&] {
        for (auto& c : checks) {
          std::lock_guard<std::mutex> lock(c->m);
          if (c->received < c->expected) return false;
        }
        std::lock_guard<std::mutex> lock(sm);
        return seqs.size() >= static_cast<std::size_t>(n_stream);
      },
      40s);
  bool ok = complete;
  for (auto& c : checks) {
    std::lock_guard<std::mutex> lock(c->m);
    const bool good = c->received == c->expected && c->failure.empty();
    ok = ok && good;
    say("TYPE " + c->name + (good ? " OK" : " FAIL received=" + std::to_string(c->received) + " " + c->failure));
  }
  {
    std::lock_guard<std::mutex> lock(sm);
    bool in_order = true;
    for (std::size_t i = 0; i < seqs.size(); ++i) in_order = in_order && seqs[i] == i;
    ok = ok && in_order && payload_ok && seqs.size() == static_cast<std::size_t>(n_stream);
    say("STREAM received=" + std::to_string(seqs.size()) + " expected=" + std::to_string(n_stream) +
        " in_order=" + (in_order ? "1" : "0") + " payload_ok=" + (payload_ok ? "1" : "0"));
  }
  ack.wait_for_matched(1, 10s);
  Blob done;
  done.seq = 1;
  (void)ack.publish(done);
  say(std::string("DONE ok=") + (ok ? "1" : "0"));
  // Stay until the ack is delivered: the publisher exits after it, and we see our reader unmatched.
  hrc::comm::wait_until([&] { return stream.matched_count() == 0; }, 10s);
  return ok ? 0 : 1;
}

// --- latched ------------------------------------------------------------------------------------
int latched_pub(Participant& p) {
  auto pub = p.create_publisher<Blob>("interop/latched", hrc::comm::qos::state_latched(5)).value();
  auto keyed = p.create_publisher<Keyed>("interop/latched_keyed", hrc::comm::qos::state_latched(1)).value();
  Blob b;
  for (std::uint64_t i = 1; i <= 20; ++i) {
    b.seq = i;
    if (!pub.publish(b)) return 4;
  }
  auto k = hrc::idl::testing::make_sample<Keyed>(SampleShape::Typical);
  for (int round = 1; round <= 4; ++round) {
    for (std::int32_t id = 1; id <= 3; ++id) {
      k.robot_id = id;
      k.header.stamp.sec = round;
      if (!keyed.publish(k)) return 4;
    }
  }
  say("PUBLISHED");
  std::this_thread::sleep_for(60s);  // serves late joiners until the test kills it
  return 0;
}

int latched_sub(Participant& p) {
  std::mutex m;
  std::vector<std::uint64_t> seqs;
  std::map<std::int32_t, std::vector<std::int32_t>> rounds;
  auto sub = p.create_subscriber<Blob>("interop/latched", hrc::comm::qos::state_latched(5),
                                       [&](const Blob& b, const hrc::comm::SampleInfo&) {
                                         std::lock_guard<std::mutex> lock(m);
                                         seqs.push_back(b.seq);
                                       }).value();
  auto keyed = p.create_subscriber<Keyed>("interop/latched_keyed", hrc::comm::qos::state_latched(1),
                                          [&](const Keyed& k, const hrc::comm::SampleInfo&) {
                                            std::lock_guard<std::mutex> lock(m);
                                            rounds[k.robot_id].push_back(k.header.stamp.sec);
                                          }).value();
  hrc::comm::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return !seqs.empty() && seqs.back() == 20 && rounds.size() == 3;
      },
      15s);
  std::lock_guard<std::mutex> lock(m);
  std::string line = "LATCHED";
  for (auto s : seqs) line += " " + std::to_string(s);
  say(line);
  std::string kl = "KEYED";
  for (auto& [id, r] : rounds) {
    kl += " " + std::to_string(id) + ":";
    for (auto v : r) kl += std::to_string(v);
  }
  say(kl);
  return 0;
}

// --- sizes: one reliable sample per size, to find where a vendor pair stops delivering ----------
const std::size_t kSizes[] = {1000, 60000, 70000, 140000, 300000, 600000, 1000000, 800000, 800000, 800000, 800000};

int sizes_pub(Participant& p) {
  auto pub = p.create_publisher<Blob>("interop/sizes", Qos::keep_last(20).reliable()).value();
  if (!pub.wait_for_matched(1, 20s)) return 3;
  // Mixed-vendor matching is one-sided for up to ~1 s (DDS-INTEROP §2): a volatile Cyclone reader
  // ignores what was written before it matched. HRC_PEER_SETTLE_MS lets experiments rule that out.
  if (const char* ms = std::getenv("HRC_PEER_SETTLE_MS")) std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(ms)));
  Blob b;
  for (std::size_t i = 0; i < std::size(kSizes); ++i) {
    b.seq = i;
    b.payload.resize(kSizes[i]);
    for (std::size_t j = 0; j < kSizes[i]; ++j) b.payload[j] = static_cast<std::uint8_t>((j * 7 + j / 251 + i) & 0xff);
    if (!pub.publish(b)) return 4;
  }
  say("PUBLISHED");
  std::this_thread::sleep_for(20s);
  return 0;
}

int sizes_sub(Participant& p) {
  std::mutex m;
  std::set<std::uint64_t> got;
  auto sub = p.create_subscriber<Blob>("interop/sizes", Qos::keep_last(20).reliable(),
                                       [&](const Blob& b, const hrc::comm::SampleInfo&) {
                                         std::lock_guard<std::mutex> lock(m);
                                         bool same = b.payload.size() == kSizes[b.seq];
                                         for (std::size_t j = 0; same && j < b.payload.size(); ++j)
                                           same = b.payload[j] == static_cast<std::uint8_t>((j * 7 + j / 251 + b.seq) & 0xff);
                                         if (same) got.insert(b.seq);
                                         else say("CORRUPT seq " + std::to_string(b.seq));
                                       }).value();
  say("READY");
  hrc::comm::wait_until([&] { std::lock_guard<std::mutex> l(m); return got.size() == std::size(kSizes); }, 15s);
  std::lock_guard<std::mutex> lock(m);
  std::string line = "SIZES";
  for (std::size_t i = 0; i < std::size(kSizes); ++i) line += " " + std::to_string(kSizes[i]) + (got.count(i) ? ":ok" : ":lost");
  say(line);
  return got.size() == std::size(kSizes) ? 0 : 1;
}

// --- liveliness ---------------------------------------------------------------------------------
// HRC_PEER_RELIABLE=1: the event profile (reliable; Fast DDS asserts its liveliness itself, see
// fastdds_backend.cpp) instead of the sensor stream. HRC_PEER_IDLE=1: publish for 2 s, then only live.
// (Not 5 samples: a Fast writer can match a Cyclone reader about 1 s before the reader matches it,
// DDS-INTEROP.md section 2, and a volatile reader gets nothing written before; the watcher then
// never saw a sample, which under load made the idle kill-detection test fail now and then.)
Qos alive_qos() {
  return std::getenv("HRC_PEER_RELIABLE") ? hrc::comm::qos::event() : hrc::comm::qos::sensor_stream();
}

int alive_pub(Participant& p) {
  auto pub = p.create_publisher<Blob>("interop/alive", alive_qos()).value();
  pub.wait_for_matched(1, 20s);
  say("STARTED");
  const bool idle = std::getenv("HRC_PEER_IDLE") != nullptr;
  Blob b;
  for (std::uint64_t i = 0; i < 20 * 120; ++i) {  // at most 2 minutes
    constexpr std::uint64_t kActive = 40;  // 2 s at 20 Hz
    if (!idle || i < kActive) {
      b.seq = i;
      b.send_time_ns = mono_ns();
      (void)pub.publish(b);
    }
    if (idle && i == kActive) say("IDLE");
    std::this_thread::sleep_for(50ms);
  }
  return 0;
}

int watch_sub(Participant& p) {
  std::atomic<bool> got{false};
  std::atomic<bool> lost{false};
  hrc::comm::SubscriberListener l;
  l.on_writer_lost = [&](const hrc::comm::LivelinessStatus&) {
    if (!lost.exchange(true)) say("LOST " + std::to_string(mono_ns()));
  };
  auto sub = p.create_subscriber<Blob>("interop/alive", alive_qos(),
                                       [&](const Blob&, const hrc::comm::SampleInfo&) {
                                         if (!got.exchange(true)) say("RECEIVING");
                                       }, l).value();
  hrc::comm::wait_until([&] { return lost.load(); }, 60s);
  return lost ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s matrix-pub|matrix-sub|latched-pub|latched-sub|alive-pub|watch-sub [N]\n", argv[0]);
    return 2;
  }
  const std::string role = argv[1];
  const int n = argc > 2 ? std::atoi(argv[2]) : 1000;
  auto cfg = hrc::comm::config_from_environment();
  if (!cfg) {
    std::fprintf(stderr, "%s\n", cfg.error().message.c_str());
    return 2;
  }
  cfg->name = "interop_peer_" + role;
  auto part = Participant::create(*cfg);
  if (!part) {
    std::fprintf(stderr, "%s\n", part.error().message.c_str());
    return 2;
  }
  auto& p = **part;
  if (role == "matrix-pub") return matrix_pub(p, n);
  if (role == "matrix-sub") return matrix_sub(p, n);
  if (role == "latched-pub") return latched_pub(p);
  if (role == "latched-sub") return latched_sub(p);
  if (role == "sizes-pub") return sizes_pub(p);
  if (role == "sizes-sub") return sizes_sub(p);
  if (role == "alive-pub") return alive_pub(p);
  if (role == "watch-sub") return watch_sub(p);
  std::fprintf(stderr, "unknown role %s\n", role.c_str());
  return 2;
}
