/// hrc-collab-cmd (`hrc collab cmd`): one authoring command to the running collaboration service,
/// over DDS, and its answer, so that a task can be authored and acted from a shell without
/// writing AuthoringCommand JSON by hand (README "Authoring commands").
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/comm/wait.hpp"
#include "hrc_idl/collaboration.hpp"
#include "trigger_gate_text.hpp"

namespace {

namespace cm = hrc_collaboration::msg;
using namespace std::chrono_literals;
constexpr const char* kTool = "hrc-collab-cmd";

constexpr const char* kUsage =
    "usage: hrc collab cmd <action> [key=value ...] [--timeout S]\n"
    "Sends one authoring command to the running collaboration service and prints its answer.\n"
    "actions: record, stop_recording, extend, group, ungroup, record_example, clear_examples, trim,\n"
    "  assign, preview, act, teach_missed, stop, save, load, status (their arguments: the service\n"
    "  README, \"Authoring commands\"); task_id=... and step_index=... fill the command's fields,\n"
    "  every other key=value is an argument.\n"
    "examples:\n"
    "  hrc collab cmd record task_id=assembly robots=arm\n"
    "  hrc collab cmd stop_recording\n"
    "  hrc collab cmd group type=trigger name=wave robot=arm start_s=1.2 end_s=2.9\n"
    "  hrc collab cmd act\n"
    "  hrc collab cmd teach_missed robot=arm      # the robot did not react to the gesture\n"
    "  hrc collab cmd teach_missed within=8       # ... which ended up to 8 s ago (default 2, max 30)\n"
    "  hrc collab cmd clear_examples step_index=0 example=1   # undo that example of group 0\n"
    "  hrc collab cmd status                      # the answer, and while acting where each robot is\n"
    "                                             # (and how near the gesture it waits for is)\n"
    "options:\n"
    "  --timeout S  how long to wait for the service and its answer, seconds (default 10)\n"
    "environment: HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE, HRC_DDS_PROFILE, as for every hrc tool\n"
    "exit codes: 0 done, 1 no service or no answer, 2 bad usage or the service refused the command\n";

/// While acting, one line per robot from its latched SyncProgress (they arrive once the reader
/// has matched the service's writer); a robot that waits for a gesture also gets its latest
/// TriggerScore, if frames flow (about 10 a second).
void print_positions(hrc::comm::Subscriber<cm::SyncProgress>& sub, std::mutex& m,
                     const std::map<std::int32_t, cm::SyncProgress>& positions,
                     const std::map<std::int32_t, cm::TriggerScore>& scores, const std::string& task) {
  if (sub.wait_for_matched(1, 1s)) hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return !positions.empty();
  }, 500ms);
  const auto score_of = [&](const cm::SyncProgress& p) -> const cm::TriggerScore* {
    const auto it = scores.find(p.robot_id);
    return it != scores.end() && it->second.task_id == task && it->second.step_index == p.step_index ? &it->second : nullptr;
  };
  hrc::comm::wait_until([&] {  // the scores of the robots that wait
    std::lock_guard<std::mutex> lock(m);
    return std::all_of(positions.begin(), positions.end(), [&](const auto& kv) {
      return kv.second.task_id != task || !kv.second.waiting_for_human || score_of(kv.second);
    });
  }, 500ms);
  std::lock_guard<std::mutex> lock(m);
  for (const auto& [robot, p] : positions) {
    if (p.task_id != task) continue;  // an earlier task's
    std::cout << "robot " << robot << ": ";
    if (p.step_index >= p.step_count) {
      std::cout << "done (" << p.step_count << " groups)\n";
    } else if (p.waiting_for_human) {
      std::cout << "group " << p.step_index << " of " << p.step_count << ", waiting for the human's gesture";
      if (const auto* sc = score_of(p)) {
        char line[160];
        std::snprintf(line, sizeof line, " '%s' (score %.2f%s; it fires below %.2f)", sc->trigger_id.c_str(), sc->score,
                      hrc::collaboration::client::gate_text(sc->gate).phrase, sc->level);
        std::cout << line;
      }
      std::cout << "\n";
    } else {
      std::cout << "group " << p.step_index << " of " << p.step_count << ", " << static_cast<int>(p.progress * 100.0f + 0.5f)
                << " % (following the human)\n";
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = hrc::cli;
  auto a = cli::parse_args(argc, argv, 1, {{"timeout", true}});
  if (!a) return cli::usage_error(kTool, a.error().message);
  if (a->has("help")) {
    std::cout << kUsage;
    return cli::kOk;
  }
  if (a->positional.empty()) return cli::usage_error(kTool, "missing the action (see --help)");
  const auto timeout_s = a->get_double("timeout", 10.0, 0.1, 600.0);
  if (!timeout_s) return cli::usage_error(kTool, timeout_s.error().message);
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(*timeout_s));

  cm::AuthoringCommand c;
  c.op = cm::AuthoringOp::AUTHORING_SET_PARAM;
  const std::string action = a->positional[0];
  c.args.push_back({"action", action});
  for (std::size_t i = 1; i < a->positional.size(); ++i) {
    const std::string& kv = a->positional[i];
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) return cli::usage_error(kTool, "'" + kv + "' is not key=value");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (key == "task_id") {
      c.task_id = value;
    } else if (key == "step_index") {
      char* end = nullptr;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end || v < 0 || v > 100000)
        return cli::usage_error(kTool, "step_index = '" + value + "' must be an integer in [0, 100000]");
      c.step_index = static_cast<std::uint32_t>(v);
    } else {
      c.args.push_back({key, value});
    }
  }
  c.command_id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
  const std::string head = "command " + std::to_string(c.command_id) + " " + action + ":";

  int code = cli::kOk;
  auto part = cli::make_participant(kTool, code);
  if (!part) return code;
  std::mutex m;
  std::optional<cm::TaskState> answer;
  auto states = part->create_subscriber<cm::TaskState>(
      "collaboration/task_state", hrc::comm::qos::state_latched(), [&](const cm::TaskState& s, const hrc::comm::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        if (s.message.find(head) != std::string::npos) answer = s;
      });
  std::map<std::int32_t, cm::SyncProgress> positions;  // status: each robot's latched position
  std::map<std::int32_t, cm::TriggerScore> scores;     // and the latest score of a gesture awaited
  std::optional<hrc::comm::Subscriber<cm::SyncProgress>> position_sub;
  std::optional<hrc::comm::Subscriber<cm::TriggerScore>> score_sub;
  if (action == "status") {
    auto sub = part->create_subscriber<cm::SyncProgress>(
        "collaboration/sync_progress", hrc::comm::qos::state_latched(), [&](const cm::SyncProgress& p, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          positions[p.robot_id] = p;
        });
    if (sub) position_sub.emplace(std::move(*sub));
    auto ssub = part->create_subscriber<cm::TriggerScore>(
        "collaboration/trigger_score", hrc::comm::qos::event(), [&](const cm::TriggerScore& sc, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          scores[sc.robot_id] = sc;
        });
    if (ssub) score_sub.emplace(std::move(*ssub));
  }
  auto commands = part->create_publisher<cm::AuthoringCommand>("collaboration/authoring", hrc::comm::qos::event());
  if (!states || !commands) {
    std::cerr << kTool << ": cannot create the DDS endpoints\n";
    return cli::kUnavailable;
  }
  // Commands are volatile: send only once the service's reader is there.
  if (!commands->wait_for_matched(1, timeout) || !states->wait_for_matched(1, timeout)) {
    std::cerr << kTool << ": no collaboration service answers on domain " << part->config().domain_id
              << ", namespace '" << part->config().ns << "' within " << *timeout_s
              << " s (is it running? HRC_DOMAIN_ID, HRC_NAMESPACE and HRC_DDS_PROFILE must match the cell's)\n";
    return cli::kFailure;
  }
  if (!commands->publish(c)) {
    std::cerr << kTool << ": the command could not be sent\n";
    return cli::kFailure;
  }
  const bool answered = hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return answer.has_value();
  }, timeout);
  if (!answered) {
    std::cerr << kTool << ": no answer to '" << action << "' within " << *timeout_s << " s\n";
    return cli::kFailure;
  }
  const std::string& msg = answer->message;
  const bool ok = msg.find(head + " ok") != std::string::npos;
  (ok ? std::cout : std::cerr) << msg.substr(msg.find(head)) << "\n";
  if (!answer->active_step.empty())
    std::cout << "task '" << answer->task_id << "', step " << answer->step_index << " '" << answer->active_step << "'\n";
  if (position_sub && msg.rfind("mode=Action;", 0) == 0) print_positions(*position_sub, m, positions, scores, answer->task_id);
  return ok ? cli::kOk : cli::kUsage;
}
