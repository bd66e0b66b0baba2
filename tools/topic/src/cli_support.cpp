// Option parsing, exit codes, stop signals and topic names shared by the DDS tools.
#include "cli_support.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace hrc::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }

}  // namespace

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = options.find(name);
  if (it == options.end()) return std::nullopt;
  return it->second;
}

Result<long long> Args::get_int(const std::string& name, long long fallback, long long lo, long long hi) const {
  auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const long long n = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || n < lo || n > hi) {
    return make_error(ErrorCode::InvalidArgument, "--" + name + " " + *v + " is not an integer in " +
                                                      std::to_string(lo) + ".." + std::to_string(hi));
  }
  return n;
}

Result<double> Args::get_double(const std::string& name, double fallback, double lo, double hi) const {
  auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || !(d >= lo && d <= hi)) {
    char range[64];
    std::snprintf(range, sizeof range, "%g..%g", lo, hi);
    return make_error(ErrorCode::InvalidArgument, "--" + name + " " + *v + " is not a number in " + range);
  }
  return d;
}

Result<Args> parse_args(int argc, char** argv, int first, const std::vector<OptSpec>& specs) {
  Args out;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || a == "--") {
      out.positional.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name.resize(eq);
    }
    if (name == "help") {
      out.options["help"] = "";
      continue;
    }
    const OptSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (!spec) return make_error(ErrorCode::InvalidArgument, "unknown option --" + name);
    if (!spec->takes_value) {
      if (inline_value) return make_error(ErrorCode::InvalidArgument, "--" + name + " takes no value");
      out.options[name] = "";
    } else if (inline_value) {
      out.options[name] = *inline_value;
    } else {
      if (i + 1 >= argc) return make_error(ErrorCode::InvalidArgument, "--" + name + " needs a value");
      out.options[name] = argv[++i];
    }
  }
  return out;
}

int usage_error(const char* tool, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n(see %s --help)\n", tool, message.c_str(), tool);
  return kUsage;
}

void install_stop_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

bool stop_requested() { return g_stop.load(); }

std::optional<comm::ParticipantConfig> environment_config(const char* tool, int& exit_code) {
  comm::ParticipantConfig defaults;
  defaults.name = tool;
  auto cfg = comm::config_from_environment(defaults);
  if (!cfg) {
    exit_code = usage_error(tool, cfg.error().message);
    return std::nullopt;
  }
  return *cfg;
}

std::shared_ptr<comm::Participant> make_participant(const char* tool, int& exit_code) {
  auto cfg = environment_config(tool, exit_code);
  if (!cfg) return nullptr;
  auto part = comm::Participant::create(*cfg);
  if (!part) {
    std::fprintf(stderr, "%s: DDS unavailable: %s\n", tool, part.error().message.c_str());
    exit_code = part.error().code == ErrorCode::InvalidArgument ? kUsage : kUnavailable;
    return nullptr;
  }
  return *part;
}

std::string topic_argument(const std::string& arg) {
  if (arg.rfind("rt/", 0) == 0) return arg.substr(2);
  return arg;
}

std::string dds_topic_name(const std::string& arg, const std::string& ns) {
  if (arg.rfind("rt/", 0) == 0) return arg;
  if (!arg.empty() && arg.front() == '/') return "rt" + arg;
  return ns.empty() ? "rt/" + arg : "rt/" + ns + "/" + arg;
}

std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace hrc::cli
