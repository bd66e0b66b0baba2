// hrc-topic: list, echo, measure and publish the cell's DDS topics. Reference: docs/cli.md.
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "cli_support.hpp"
#include "topic_commands.hpp"
#include "type_registry.hpp"

using namespace hrc::cli;

namespace {

constexpr const char* kUsageText = R"(usage: hrc-topic <command> [options]

commands:
  list    topics in the domain with their type and numbers of writers and readers
  echo    print the samples of a topic, one JSON object per line
  hz      rate of a topic, per window
  pub     publish samples given as JSON
  types   the topic types hrc-topic knows

Run 'hrc-topic <command> --help' for the options of a command.
The participant follows HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE and HRC_DDS_PROFILE.
Topic names: "robot/joint_states" is relative to the namespace (rt/<ns>/robot/joint_states),
"/x/y" is absolute (rt/x/y), "rt/hrc/robot/joint_states" is a full DDS name.

exit codes: 0 ok, 1 failure (timeout, not found, bad JSON), 2 usage, 3 DDS unavailable
)";

const std::map<std::string, const char*> kHelp = {
    {"list", R"(usage: hrc-topic list [--timeout-ms 1500] [--json]

Listens to DDS discovery for --timeout-ms and prints every topic with its type name and the numbers
of writers and readers (Fast DDS and Cyclone DDS endpoints alike). --json prints one JSON array.
)"},
    {"echo", R"(usage: hrc-topic echo <topic> [--type pkg::msg::Type] [--count N] [--timeout-ms T]
                      [--qos sensor|state|event|command] [--info]

Prints each sample as one line of JSON. Without --type the type is found by discovery (waits up to
--timeout-ms, default 5000, for an endpoint of the topic). --count N exits after N samples (exit 1 if
fewer arrived within --timeout-ms); --timeout-ms 0 (default) waits forever.
QoS: by default best effort, volatile (matches every writer, but shows no earlier samples). State
topics (system/heartbeat, robot/status, ...) need --qos state to receive the latched last values.
--info wraps each line as {"source_timestamp_ns": ..., "sample": {...}}.
)"},
    {"hz", R"(usage: hrc-topic hz <topic> [--type T] [--window-s 5] [--count-windows N] [--qos Q] [--json]

Prints, per window, the rate and the min/max/standard deviation of the intervals between samples
(receive times). --count-windows 0 (default) runs until interrupted.
)"},
    {"pub", R"(usage: hrc-topic pub <topic> --type pkg::msg::Type --json '{...}' [--rate HZ] [--count N]
                     [--qos sensor|state|event|command] [--wait-ms 2000] [--print]

Publishes the sample parsed from --json: fields by IDL name, missing fields keep their defaults,
unknown fields are errors; enums by enumerator name; doubles also as "nan", "inf", "-inf".
--count N samples (default 1; 0 = until interrupted) at --rate HZ (default 1). Waits up to --wait-ms
for a matched reader before the first sample and for acknowledgments after the last.
QoS: event (reliable, volatile) by default; use --qos state for a reader with state QoS (transient
local readers do not match a volatile writer). --print echoes each sample sent.
)"},
    {"types", "usage: hrc-topic types [--json]\n\nThe topic types (IDL name and DDS type name).\n"},
};

int topic_types_cmd(const Args& args) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& t : topic_types()) {
    if (args.has("json")) {
      a.push_back({{"idl_name", t.idl_name}, {"dds_type_name", t.dds_type_name}});
    } else {
      std::printf("%-44s %s\n", std::string(t.idl_name).c_str(), std::string(t.dds_type_name).c_str());
    }
  }
  if (args.has("json")) std::printf("%s\n", json_line(a).c_str());
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsageText, argc < 2 ? stderr : stdout);
    return argc < 2 ? kUsage : kOk;
  }
  const std::string cmd = argv[1];
  static const std::map<std::string, std::vector<OptSpec>> specs = {
      {"list", {{"timeout-ms"}, {"json", false}}},
      {"echo", {{"type"}, {"count"}, {"timeout-ms"}, {"qos"}, {"info", false}}},
      {"hz", {{"type"}, {"window-s"}, {"count-windows"}, {"qos"}, {"json", false}}},
      {"pub", {{"type"}, {"json"}, {"rate"}, {"count"}, {"qos"}, {"wait-ms"}, {"print", false}}},
      {"types", {{"json", false}}},
  };
  auto spec = specs.find(cmd);
  if (spec == specs.end()) return usage_error("hrc-topic", "unknown command '" + cmd + "'");
  auto args = parse_args(argc, argv, 2, spec->second);
  if (!args) return usage_error("hrc-topic", args.error().message);
  if (args->has("help")) {
    std::fputs(kHelp.at(cmd), stdout);
    return kOk;
  }
  try {
    if (cmd == "list") return topic_list(*args);
    if (cmd == "echo") return topic_echo(*args);
    if (cmd == "hz") return topic_hz(*args);
    if (cmd == "pub") return topic_pub(*args);
    return topic_types_cmd(*args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrc-topic: %s\n", e.what());
    return kFailure;
  }
}
