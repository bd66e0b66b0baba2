#pragma once
/// @file logger.hpp
/// Structured logging: one named logger per component, fmt-style format strings checked at compile time,
/// a replaceable sink (text to stderr by default, JSON lines under containers, a capture sink in tests).
#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace hrc::log {

enum class Level { Debug, Info, Warn, Error };
const char* to_string(Level l);

/// One log record as a sink sees it.
struct Record {
  Level level;
  std::string_view logger;
  std::string_view message;
  std::int64_t wall_time_ns;
};

/// Where records go. Install with set_sink(); the default writes text lines to stderr.
using Sink = std::function<void(const Record&)>;
void set_sink(Sink sink);
/// Text sink ("2026-12-13T11:40:00.123Z INFO  [mocap] message") or JSON-lines sink.
Sink text_sink();
Sink json_sink();
/// HRC_LOG_FORMAT=json selects the JSON sink, HRC_LOG_LEVEL=debug|info|warn|error the threshold.
void configure_from_environment();
/// A wall-clock time (ns since the epoch) as the log writes it: 2026-12-22T04:12:37.123Z.
std::string iso_time(std::int64_t ns);
void set_level(Level min);
Level level();

class Logger {
 public:
  explicit Logger(std::string name) : name_(std::move(name)) {}
  const std::string& name() const { return name_; }
  bool enabled(Level l) const { return l >= level(); }
  void write(Level l, std::string_view message) const;
  template <class... Args>
  void log(Level l, fmt::format_string<Args...> f, Args&&... args) const {
    if (enabled(l)) write(l, fmt::format(f, std::forward<Args>(args)...));
  }

 private:
  std::string name_;
};

}  // namespace hrc::log

#define HRC_LOG_DEBUG(logger, ...) (logger).log(::hrc::log::Level::Debug, __VA_ARGS__)
#define HRC_LOG_INFO(logger, ...) (logger).log(::hrc::log::Level::Info, __VA_ARGS__)
#define HRC_LOG_WARN(logger, ...) (logger).log(::hrc::log::Level::Warn, __VA_ARGS__)
#define HRC_LOG_ERROR(logger, ...) (logger).log(::hrc::log::Level::Error, __VA_ARGS__)
