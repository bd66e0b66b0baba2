#pragma once
/// @file bench_core.hpp
/// Vendor-free part of the ping/pong benchmark, shared by the hrc program and the two raw-vendor programs
/// (which must not be linked together, see docs/benchmarks.md). Each program only adapts "send a Blob" and
/// "a Blob arrived" to its API; the protocol, timing and the JSON result line live here.
///
/// Protocol on two topics ("bench/ping" ping->pong, "bench/pong" pong->ping), Blob{seq, send_time_ns, payload}:
///   seq < 2^63              latency probe: pong echoes the received sample unchanged
///   seq = 2^63 | i          throughput sample: pong counts it
///   seq = 2^64 - 1          end of the throughput phase: pong replies {2^63 | count, window_ns}, then exits
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <sys/resource.h>
#include <vector>

namespace hrc::bench {

constexpr std::uint64_t kThroughputBit = std::uint64_t{1} << 63;
constexpr std::uint64_t kStop = ~std::uint64_t{0};

inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Options {
  std::string role{"ping"};  ///< ping (measures, prints JSON) or pong (echo and sink)
  std::size_t size{64};      ///< payload bytes
  int rounds{2000};          ///< measured round trips
  int warmup{200};           ///< discarded round trips
  double duration_s{2.0};    ///< throughput phase
  double timeout_s{60.0};    ///< hard bound for the whole process
  int domain{-1};            ///< raw programs: domain id (default HRC_DOMAIN_ID or 0)
};

[[noreturn]] inline void usage(const char* prog) {
  std::fprintf(stderr,
               "usage: %s --role ping|pong [--size BYTES] [--rounds N] [--warmup N] [--duration S] [--timeout S]"
               " [--domain ID]\n",
               prog);
  std::exit(2);
}

inline Options parse_options(int argc, char** argv) {
  Options o;
  if (const char* d = std::getenv("HRC_DOMAIN_ID")) o.domain = std::atoi(d);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(argv[0]);
      return argv[++i];
    };
    if (a == "--role") o.role = next();
    else if (a == "--size") o.size = static_cast<std::size_t>(std::strtoull(next(), nullptr, 10));
    else if (a == "--rounds") o.rounds = std::atoi(next());
    else if (a == "--warmup") o.warmup = std::atoi(next());
    else if (a == "--duration") o.duration_s = std::atof(next());
    else if (a == "--timeout") o.timeout_s = std::atof(next());
    else if (a == "--domain") o.domain = std::atoi(next());
    else usage(argv[0]);
  }
  if (o.role != "ping" && o.role != "pong") usage(argv[0]);
  if (o.domain < 0) o.domain = 0;
  return o;
}

/// Ping side: the receive callback reports each reply; the main thread waits for a given sequence number.
class PingState {
 public:
  void on_reply(std::uint64_t seq, std::int64_t t_ns) {
    {
      std::lock_guard<std::mutex> lock(m_);
      seq_ = seq;
      t_ = t_ns;
      fresh_ = true;
    }
    cv_.notify_one();
  }
  /// Waits for the reply with `seq` (later replies of older probes are ignored).
  bool wait_seq(std::uint64_t seq, std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] { return fresh_ && seq_ == seq; });
  }
  /// Waits for the throughput reply; returns {count, window_ns}.
  bool wait_throughput(std::chrono::nanoseconds timeout, std::uint64_t& count, std::int64_t& window_ns) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, timeout, [&] { return fresh_ && (seq_ & kThroughputBit) && seq_ != kStop; })) return false;
    count = seq_ & ~kThroughputBit;
    window_ns = t_;
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t seq_{0};
  std::int64_t t_{0};
  bool fresh_{false};
};

/// Pong side: classifies each sample; the program echoes or replies.
class PongState {
 public:
  enum class Action { Echo, None, Reply };
  Action on_sample(std::uint64_t seq) {
    if (seq < kThroughputBit) return Action::Echo;
    const std::int64_t t = now_ns();
    std::lock_guard<std::mutex> lock(m_);
    if (seq == kStop) {
      if (!done_) {
        reply_seq_ = kThroughputBit | count_;
        reply_window_ns_ = count_ >= 2 ? last_ns_ - first_ns_ : 0;
      }
      done_ = true;
      cv_.notify_all();
      return Action::Reply;
    }
    if (count_ == 0) first_ns_ = t;
    last_ns_ = t;
    ++count_;
    return Action::None;
  }
  std::uint64_t reply_seq() const { return reply_seq_; }
  std::int64_t reply_window_ns() const { return reply_window_ns_; }
  bool wait_done(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] { return done_; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t count_{0};
  std::int64_t first_ns_{0}, last_ns_{0};
  std::uint64_t reply_seq_{0};
  std::int64_t reply_window_ns_{0};
  bool done_{false};
};

/// CPU time (user + system, all threads) of this process so far, in microseconds.
inline double process_cpu_us() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e6 +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

/// The ping run. `send(seq, t_ns)` publishes the prebuilt sample with these fields (false on a vendor error),
/// `ready()` is true once both local endpoints are matched. Prints one JSON line to stdout.
/// Returns the process exit code.
template <class SendFn, class ReadyFn>
int run_ping(const Options& o, const char* impl, const char* vendor, PingState& st, SendFn send, ReadyFn ready) {
  using namespace std::chrono;
  const auto t_start = steady_clock::now();
  const auto deadline = t_start + duration<double>(o.timeout_s);
  while (!ready()) {
    if (steady_clock::now() > deadline) {
      std::fprintf(stderr, "ping: no match within %.0f s\n", o.timeout_s);
      return 3;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  const double match_ms = duration<double, std::milli>(steady_clock::now() - t_start).count();
  // Two-sided readiness: our writer may be matched before the pong's reader knows it. Repeat probe 0
  // until its echo arrives.
  {
    bool ok = false;
    for (int i = 0; i < 100 && !ok && steady_clock::now() < deadline; ++i) {
      send(0, now_ns());
      ok = st.wait_seq(0, milliseconds(200));
    }
    if (!ok) {
      std::fprintf(stderr, "ping: no echo from pong\n");
      return 3;
    }
  }
  // A round trip of a large sample may take long on a busy machine: bound each one.
  const auto per_rtt_timeout = milliseconds(o.size >= 512 * 1024 ? 5000 : 2000);
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(o.rounds));
  int timeouts = 0, send_errors = 0;
  const int total = o.warmup + o.rounds;
  double cpu0 = process_cpu_us();
  for (int i = 1; i <= total && steady_clock::now() < deadline; ++i) {
    if (i == o.warmup + 1) cpu0 = process_cpu_us();
    const auto seq = static_cast<std::uint64_t>(i);
    const std::int64_t t0 = now_ns();
    if (!send(seq, t0)) {
      ++send_errors;
      continue;
    }
    if (!st.wait_seq(seq, per_rtt_timeout)) {
      if (++timeouts > 10) break;
      continue;
    }
    const std::int64_t t1 = now_ns();
    if (i > o.warmup) rtt_us.push_back(static_cast<double>(t1 - t0) / 1000.0);
  }
  // CPU of this process per measured round trip (one write, one delivery, vendor threads): far less
  // sensitive to other load on the machine than the wall-clock figures.
  const double cpu_per_rtt = rtt_us.empty() ? 0.0 : (process_cpu_us() - cpu0) / static_cast<double>(rtt_us.size());
  // Throughput: back to back for duration_s, then the stop marker (the newest sample of a reliable
  // keep-last writer always arrives).
  std::uint64_t sent = 0, tx_errors = 0;
  const auto t_end = steady_clock::now() + duration<double>(o.duration_s);
  const double tx_cpu0 = process_cpu_us();
  const std::int64_t tx0 = now_ns();
  std::uint64_t i = 0;
  while (steady_clock::now() < t_end) {
    if (send(kThroughputBit | i++, now_ns())) ++sent;
    else ++tx_errors;
  }
  const double tx_s = static_cast<double>(now_ns() - tx0) / 1e9;
  // CPU of the writing process per sample sent back to back: the writer's cost, nearly independent of
  // how the two cores were shared during the phase (the received rate is not).
  const double tx_cpu_per_sample = sent ? (process_cpu_us() - tx_cpu0) / static_cast<double>(sent) : 0.0;
  std::uint64_t count = 0;
  std::int64_t window_ns = 0;
  bool got = false;
  for (int k = 0; k < 60 && !got && steady_clock::now() < deadline; ++k) {
    send(kStop, now_ns());
    got = st.wait_throughput(milliseconds(500), count, window_ns);
  }
  const double samples_per_s =
      (got && count >= 2 && window_ns > 0) ? static_cast<double>(count - 1) / (static_cast<double>(window_ns) / 1e9) : 0.0;
  const double rtt_med = percentile(rtt_us, 0.5);
  std::printf(
      "{\"impl\":\"%s\",\"vendor\":\"%s\",\"size\":%zu,\"rounds\":%zu,\"timeouts\":%d,\"send_errors\":%d,"
      "\"match_ms\":%.1f,\"rtt_median_us\":%.2f,\"rtt_p99_us\":%.2f,\"rtt_min_us\":%.2f,\"one_way_median_us\":%.2f,"
      "\"one_way_p99_us\":%.2f,\"tx_sent\":%llu,\"tx_errors\":%llu,\"tx_per_s\":%.1f,\"rx_count\":%llu,\"rx_window_s\":%.3f,"
      "\"samples_per_s\":%.1f,\"mb_per_s\":%.3f,\"ping_cpu_us_per_rtt\":%.2f,\"tx_cpu_us_per_sample\":%.2f}\n",
      impl, vendor, o.size, rtt_us.size(), timeouts, send_errors, match_ms, rtt_med, percentile(rtt_us, 0.99),
      percentile(rtt_us, 0.0), rtt_med / 2.0, percentile(rtt_us, 0.99) / 2.0, static_cast<unsigned long long>(sent),
      static_cast<unsigned long long>(tx_errors), tx_s > 0 ? static_cast<double>(sent) / tx_s : 0.0,
      static_cast<unsigned long long>(count), static_cast<double>(window_ns) / 1e9, samples_per_s,
      samples_per_s * static_cast<double>(o.size) / 1e6, cpu_per_rtt, tx_cpu_per_sample);
  std::fflush(stdout);
  return (rtt_us.empty() || !got) ? 4 : 0;
}

/// The pong run: waits (bounded) until the stop marker was answered, then lingers so the reply is delivered.
template <class AckFn>
int run_pong(const Options& o, PongState& st, AckFn wait_acks) {
  using namespace std::chrono;
  if (!st.wait_done(duration_cast<nanoseconds>(duration<double>(o.timeout_s)))) {
    std::fprintf(stderr, "pong: no stop marker within %.0f s\n", o.timeout_s);
    return 3;
  }
  wait_acks(seconds(2));
  std::this_thread::sleep_for(milliseconds(300));  // ping may repeat the stop marker once more
  return 0;
}

}  // namespace hrc::bench
