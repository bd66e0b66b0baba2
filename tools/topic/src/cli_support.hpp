#pragma once
/// @file cli_support.hpp
/// Shared by hrc-topic and hrc-service: option parsing, exit codes, stop signals, participants and
/// topic-name resolution.
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrc/comm/participant.hpp"
#include "hrc/comm/result.hpp"

namespace hrc::cli {

/// Process exit codes of the DDS tools (docs/cli.md).
enum ExitCode : int { kOk = 0, kFailure = 1, kUsage = 2, kUnavailable = 3 };

/// A command's option: `--name VALUE` when takes_value, else a flag.
struct OptSpec {
  std::string name;
  bool takes_value{true};
};

/// Positional arguments and options of one command line.
struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  ///< flags map to ""
  bool has(const std::string& name) const { return options.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;
  /// Integer option in [lo, hi], or `fallback` when absent; the error names the option and the range.
  Result<long long> get_int(const std::string& name, long long fallback, long long lo, long long hi) const;
  /// Floating-point option in [lo, hi], or `fallback` when absent.
  Result<double> get_double(const std::string& name, double fallback, double lo, double hi) const;
};

/// Parses argv[first..argc) against `specs` ("--help" is always accepted); unknown options are errors.
Result<Args> parse_args(int argc, char** argv, int first, const std::vector<OptSpec>& specs);

/// Prints "<tool>: <message>" and a hint to stderr and returns kUsage.
int usage_error(const char* tool, const std::string& message);

/// SIGINT/SIGTERM set a flag that long-running commands poll.
void install_stop_signals();
bool stop_requested();

/// A participant from the environment (HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE, HRC_DDS_PROFILE); on error
/// prints it and sets `exit_code` (kUsage for a bad variable, kUnavailable when DDS cannot start).
std::shared_ptr<comm::Participant> make_participant(const char* tool, int& exit_code);
/// The environment's participant config (exits with kUsage semantics on error, like make_participant).
std::optional<comm::ParticipantConfig> environment_config(const char* tool, int& exit_code);

/// A topic argument as Participant::create_* take it: "rt/a/b" (a full DDS name) becomes "/a/b"
/// (absolute); "a/b" (relative to the namespace) and "/a/b" are kept.
std::string topic_argument(const std::string& arg);
/// The full DDS name of a topic argument: "rt/a/b" as is, "/a/b" -> "rt/a/b", "a/b" -> "rt/<ns>/a/b".
std::string dds_topic_name(const std::string& arg, const std::string& ns);

/// Wall-clock nanoseconds since the epoch.
std::int64_t wall_now_ns();

}  // namespace hrc::cli
