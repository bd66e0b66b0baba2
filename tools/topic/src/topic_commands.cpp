// hrc-topic list / echo / hz / pub. Reference: docs/cli.md.
#include "topic_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "hrc/comm/discovery.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "type_registry.hpp"

namespace hrc::cli {
namespace {

constexpr const char* kTool = "hrc-topic";
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

int fail(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", kTool, message.c_str());
  return kFailure;
}

int discovery_failure(const Error& e) {
  std::fprintf(stderr, "%s: DDS unavailable: %s\n", kTool, e.message.c_str());
  return e.code == ErrorCode::InvalidArgument ? kUsage : kUnavailable;
}

/// The type of `topic`: --type if given, else the first discovered type name that hrc::idl knows.
/// Discovery runs on `part`, the participant the caller subscribes with: a second Cyclone participant in
/// this process could leave it blind to Fast DDS writers (comm::discover_topics, docs/dds-interop.md).
const TopicType* resolve_type(const Args& args, const std::string& topic, milliseconds wait,
                              const comm::Participant& part, int& code) {
  if (auto t = args.get("type")) {
    const TopicType* type = find_topic_type(*t);
    if (!type) code = usage_error(kTool, "--type " + *t + " is not a topic type of hrc::idl (see hrc-topic types)");
    return type;
  }
  const std::string name = dds_topic_name(topic, part.config().ns);
  const TopicType* found = nullptr;
  std::string unknown;
  auto r = comm::discover_topics(part, wait, [&](const std::vector<comm::TopicInfo>& topics) {
    for (const auto& t : topics) {
      if (t.name != name) continue;
      if ((found = find_topic_type(t.type_name))) return true;
      unknown = t.type_name;
    }
    return false;
  });
  if (!r) {
    code = discovery_failure(r.error());
    return nullptr;
  }
  if (!found) {
    code = fail(unknown.empty() ? "no writer or reader of " + name + " seen within " + std::to_string(wait.count()) +
                                      " ms; give --type"
                                : name + " has type " + unknown + ", which hrc::idl does not know");
  }
  return found;
}

}  // namespace

Result<comm::Qos> qos_option(const Args& args, const comm::Qos& fallback) {
  auto q = args.get("qos");
  if (!q) return fallback;
  if (*q == "sensor") return comm::qos::sensor_stream();
  if (*q == "state") return comm::qos::state_latched();
  if (*q == "event") return comm::qos::event();
  if (*q == "command") return comm::qos::command();
  return make_error(ErrorCode::InvalidArgument, "--qos " + *q + " is not one of: sensor, state, event, command");
}

int topic_list(const Args& args) {
  auto timeout = args.get_int("timeout-ms", 1500, 0, 3600000);
  if (!timeout) return usage_error(kTool, timeout.error().message);
  int code = kOk;
  auto cfg = environment_config(kTool, code);
  if (!cfg) return code;
  auto topics = comm::discover_topics(*cfg, milliseconds(*timeout));
  if (!topics) return discovery_failure(topics.error());
  if (args.has("json")) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& t : *topics) {
      a.push_back({{"name", t.name}, {"type", t.type_name}, {"writers", t.writers}, {"readers", t.readers}});
    }
    std::printf("%s\n", json_line(a).c_str());
    return kOk;
  }
  std::size_t w = 5;
  for (const auto& t : *topics) w = std::max(w, t.name.size());
  std::printf("%-*s  %-48s %7s %7s\n", static_cast<int>(w), "TOPIC", "TYPE", "WRITERS", "READERS");
  for (const auto& t : *topics) {
    std::printf("%-*s  %-48s %7d %7d\n", static_cast<int>(w), t.name.c_str(), t.type_name.c_str(), t.writers,
                t.readers);
  }
  return kOk;
}

int topic_echo(const Args& args) {
  if (args.positional.size() != 1) return usage_error(kTool, "echo takes one topic");
  auto count = args.get_int("count", 0, 0, 1LL << 40);
  auto timeout = args.get_int("timeout-ms", 0, 0, 1LL << 40);
  auto qos = qos_option(args, comm::Qos::keep_last(100).best_effort());
  if (!count) return usage_error(kTool, count.error().message);
  if (!timeout) return usage_error(kTool, timeout.error().message);
  if (!qos) return usage_error(kTool, qos.error().message);
  const std::string& topic = args.positional[0];
  int code = kOk;
  auto part = make_participant(kTool, code);
  if (!part) return code;
  const TopicType* type = resolve_type(args, topic, milliseconds(*timeout ? *timeout : 5000), *part, code);
  if (!type) return code;

  std::mutex m;
  long long received = 0;
  const bool with_info = args.has("info");
  auto sink = [&](const nlohmann::json* j, const comm::SampleInfo& info) {
    std::lock_guard<std::mutex> lock(m);
    if (*count && received >= *count) return;
    ++received;
    if (with_info) {
      nlohmann::json line = {{"source_timestamp_ns", info.source_timestamp_ns}, {"sample", *j}};
      std::printf("%s\n", json_line(line).c_str());
    } else {
      std::printf("%s\n", json_line(*j).c_str());
    }
    std::fflush(stdout);
  };
  auto sub = type->subscribe(*part, topic_argument(topic), *qos, true, sink, {});
  if (!sub) return fail("cannot subscribe to " + topic + ": " + sub.error().message);
  const auto end = Clock::now() + milliseconds(*timeout);
  install_stop_signals();
  while (!stop_requested()) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (*count && received >= *count) break;
    }
    if (*timeout && Clock::now() >= end) break;
    std::this_thread::sleep_for(milliseconds(10));
  }
  sub->reset();
  std::lock_guard<std::mutex> lock(m);
  if (*count && received < *count) {
    return fail("received " + std::to_string(received) + " of " + std::to_string(*count) + " samples on " + topic);
  }
  return kOk;
}

namespace {

/// Intervals between samples within one window.
struct Window {
  std::vector<double> intervals;  // seconds
  std::optional<Clock::time_point> last;
  long long samples{0};

  void add(Clock::time_point t) {
    if (last) intervals.push_back(std::chrono::duration<double>(t - *last).count());
    last = t;
    ++samples;
  }
  nlohmann::json report(double window_s) const {
    nlohmann::json j = {{"samples", samples}, {"window_s", window_s}, {"rate_hz", samples / window_s}};
    if (intervals.empty()) return j;
    double sum = 0, sq = 0;
    for (double d : intervals) sum += d;
    const double mean = sum / static_cast<double>(intervals.size());
    for (double d : intervals) sq += (d - mean) * (d - mean);
    j["rate_hz"] = mean > 0 ? 1.0 / mean : 0.0;
    j["min_s"] = *std::min_element(intervals.begin(), intervals.end());
    j["max_s"] = *std::max_element(intervals.begin(), intervals.end());
    j["std_s"] = std::sqrt(sq / static_cast<double>(intervals.size()));
    return j;
  }
};

void print_window(const nlohmann::json& r, bool json) {
  if (json) {
    std::printf("%s\n", json_line(r).c_str());
  } else if (!r.contains("min_s")) {
    std::printf("average rate: %.3f Hz  (%lld samples in %.1f s)\n", r["rate_hz"].get<double>(),
                r["samples"].get<long long>(), r["window_s"].get<double>());
  } else {
    std::printf("average rate: %.3f Hz\n  min: %.6f s  max: %.6f s  std dev: %.6f s  window: %lld samples\n",
                r["rate_hz"].get<double>(), r["min_s"].get<double>(), r["max_s"].get<double>(),
                r["std_s"].get<double>(), r["samples"].get<long long>());
  }
  std::fflush(stdout);
}

}  // namespace

int topic_hz(const Args& args) {
  if (args.positional.size() != 1) return usage_error(kTool, "hz takes one topic");
  auto window_s = args.get_double("window-s", 5.0, 0.01, 86400.0);
  auto windows = args.get_int("count-windows", 0, 0, 1LL << 40);
  auto qos = qos_option(args, comm::Qos::keep_last(100).best_effort());
  if (!window_s) return usage_error(kTool, window_s.error().message);
  if (!windows) return usage_error(kTool, windows.error().message);
  if (!qos) return usage_error(kTool, qos.error().message);
  const std::string& topic = args.positional[0];
  int code = kOk;
  auto part = make_participant(kTool, code);
  if (!part) return code;
  const TopicType* type = resolve_type(args, topic, milliseconds(5000), *part, code);
  if (!type) return code;
  std::mutex m;
  Window current;
  auto sink = [&](const nlohmann::json*, const comm::SampleInfo&) {
    std::lock_guard<std::mutex> lock(m);
    current.add(Clock::now());
  };
  auto sub = type->subscribe(*part, topic_argument(topic), *qos, false, sink, {});
  if (!sub) return fail("cannot subscribe to " + topic + ": " + sub.error().message);
  install_stop_signals();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*window_s));
  auto next = Clock::now() + period;
  for (long long done = 0; !stop_requested() && (*windows == 0 || done < *windows);) {
    std::this_thread::sleep_for(milliseconds(10));
    if (Clock::now() < next) continue;
    next += period;
    ++done;
    std::lock_guard<std::mutex> lock(m);
    print_window(current.report(*window_s), args.has("json"));
    auto last = current.last;
    current = Window{};
    current.last = last;  // the interval across the window boundary belongs to the next window
  }
  return kOk;
}

int topic_pub(const Args& args) {
  if (args.positional.size() != 1) return usage_error(kTool, "pub takes one topic");
  auto type_name = args.get("type");
  auto text = args.get("json");
  if (!type_name || !text) return usage_error(kTool, "pub needs --type T and --json '{...}'");
  const TopicType* type = find_topic_type(*type_name);
  if (!type) return usage_error(kTool, "--type " + *type_name + " is not a topic type of hrc::idl (see hrc-topic types)");
  auto rate = args.get_double("rate", 1.0, 0.001, 100000.0);
  auto count = args.get_int("count", 1, 0, 1LL << 40);
  auto wait = args.get_int("wait-ms", 2000, 0, 3600000);
  auto qos = qos_option(args, comm::qos::event());
  if (!rate) return usage_error(kTool, rate.error().message);
  if (!count) return usage_error(kTool, count.error().message);
  if (!wait) return usage_error(kTool, wait.error().message);
  if (!qos) return usage_error(kTool, qos.error().message);
  nlohmann::json sample;
  try {
    sample = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    return fail(std::string("--json is not valid JSON: ") + e.what());
  }
  int code = kOk;
  auto part = make_participant(kTool, code);
  if (!part) return code;
  auto pub = type->advertise(*part, topic_argument(args.positional[0]), *qos);
  if (!pub) return fail("cannot publish on " + args.positional[0] + ": " + pub.error().message);
  if (auto err = (*pub)->set(sample)) return fail("--json: " + *err + " (type " + std::string(type->idl_name) + ")");
  // Give discovery a chance to match a reader (a reader that joins later only sees latched samples).
  comm::wait_until([&] { return (*pub)->matched_count() > 0; }, milliseconds(*wait));
  install_stop_signals();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / *rate));
  auto next = Clock::now();
  for (long long i = 0; !stop_requested() && (*count == 0 || i < *count); ++i) {
    if (auto st = (*pub)->publish(); !st) return fail("publish failed: " + st.error().message);
    if (args.has("print")) std::printf("%s\n", json_line((*pub)->current()).c_str());
    if (*count != 0 && i + 1 >= *count) break;
    next += period;
    while (!stop_requested() && Clock::now() < next) {
      std::this_thread::sleep_for(std::min<Clock::duration>(next - Clock::now(), milliseconds(10)));
    }
  }
  (*pub)->wait_for_acknowledgments(milliseconds(*wait));
  return kOk;
}

}  // namespace hrc::cli
