#pragma once
/// @file cli_common.hpp
/// Small helpers shared by the hrc-collab subcommands: flags, parameters, reports.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/collaboration_model.hpp"
#include "core/tracking_dropouts.hpp"

namespace hrc::collaboration::cli {

/// Exit codes: 0 ok, 1 internal failure, 2 bad input or usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFail = 1;
inline constexpr int kExitUsage = 2;

/// Parsed "--flag value" / "--switch" arguments plus positionals.
struct Args {
  std::map<std::string, std::string> values;
  std::vector<std::string> switches;
  std::vector<std::string> positional;
  bool has(const std::string& s) const;
  std::optional<std::string> get(const std::string& k) const;
};

/// Prints "error: msg" to stderr and returns kExitUsage.
int usage_error(const std::string& msg);
/// The flags of a command followed by shared ones (kModelValueFlags, ...).
std::vector<std::string> with(std::vector<std::string> flags, const std::vector<std::string>& more);

/// Parses argv; `value_flags` take a value, the others listed in `switch_flags` do not.
Result<Args> parse_args(int argc, char** argv, int first, const std::vector<std::string>& value_flags,
                        const std::vector<std::string>& switch_flags);

/// Reads a number flag with a range check; error names the flag and the range.
Result<double> number_flag(const Args& a, const std::string& flag, double def, double lo, double hi);

/// Tracking loss for evaluation: --dropout F [--dropout-min S] [--dropout-max S] (seed 0; the
/// caller seeds each clip, e.g. with dropout_seed).
Result<DropoutConfig> dropout_from(const Args& a);
/// The dropouts of take `take` of user `user`: the same take loses the same frames in every command.
std::uint64_t dropout_seed(std::uint64_t seed, std::size_t user, std::size_t take);
/// --gap-policy bridge | hold (| raw if allow_raw).
Result<GapPolicy> gap_policy_from(const Args& a, GapPolicy def, bool allow_raw);

/// Model parameters from flags (--a, --confirm, --threshold, --sync-complete, --no-monotonic, --spring-confirm).
Result<ModelConfig> model_config_from(const Args& a, ModelConfig def);
nlohmann::json to_json(const ModelConfig& cfg);

/// Model flags shared by all evaluation commands (help text and names).
extern const std::vector<std::string> kModelValueFlags;
extern const std::vector<std::string> kModelSwitchFlags;
extern const char* kModelFlagsHelp;

/// Writes the report (--report) and the plot (--png via tools/plot/collab_eval.py); prints JSON
/// to stdout with --json, else `text`. Returns the exit code.
int finish_report(const Args& a, const nlohmann::json& report, const std::string& text);

/// Human-readable summary lines of a summarize()-style block.
std::string describe(const nlohmann::json& block);

}  // namespace hrc::collaboration::cli
