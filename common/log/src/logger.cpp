#include "hrc/log/logger.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <mutex>
#include <string>

namespace hrc::log {
namespace {

std::mutex g_mutex;
Sink& sink_ref() {
  static Sink s = text_sink();
  return s;
}
std::atomic<Level> g_level{Level::Info};

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 8);
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", static_cast<int>(c));
        else out += c;
    }
  }
  return out;
}

}  // namespace

const char* to_string(Level l) {
  switch (l) {
    case Level::Debug: return "DEBUG";
    case Level::Info: return "INFO";
    case Level::Warn: return "WARN";
    case Level::Error: return "ERROR";
  }
  return "?";
}

void set_sink(Sink sink) {
  std::lock_guard<std::mutex> lock(g_mutex);
  sink_ref() = std::move(sink);
}

Sink text_sink() {
  return [](const Record& r) {
    std::fprintf(stderr, "%s %-5s [%.*s] %.*s\n", iso_time(r.wall_time_ns).c_str(), to_string(r.level),
                 static_cast<int>(r.logger.size()), r.logger.data(), static_cast<int>(r.message.size()), r.message.data());
  };
}

Sink json_sink() {
  return [](const Record& r) {
    std::fprintf(stdout, "{\"time\":\"%s\",\"level\":\"%s\",\"logger\":\"%s\",\"msg\":\"%s\"}\n",
                 iso_time(r.wall_time_ns).c_str(), to_string(r.level), json_escape(r.logger).c_str(),
                 json_escape(r.message).c_str());
    std::fflush(stdout);
  };
}

void set_level(Level min) { g_level = min; }
Level level() { return g_level; }

void configure_from_environment() {
  if (const char* f = std::getenv("HRC_LOG_FORMAT"); f && std::string(f) == "json") set_sink(json_sink());
  if (const char* l = std::getenv("HRC_LOG_LEVEL")) {
    const std::string s(l);
    if (s == "debug") set_level(Level::Debug);
    else if (s == "info") set_level(Level::Info);
    else if (s == "warn") set_level(Level::Warn);
    else if (s == "error") set_level(Level::Error);
  }
}

void Logger::write(Level l, std::string_view message) const {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const Record r{l, name_, message, std::chrono::duration_cast<std::chrono::nanoseconds>(now).count()};
  std::lock_guard<std::mutex> lock(g_mutex);
  sink_ref()(r);
}

std::string iso_time(std::int64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return fmt::format("{}.{:03}Z", buf, (ns / 1'000'000) % 1000);
}

}  // namespace hrc::log
