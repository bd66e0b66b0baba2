/// hrc-collab-watch (`hrc collab watch`): what the running collaboration service does, as it does
/// it, one line per event: each robot's group and progress, how near the awaited gesture is
/// (TriggerScore, "Beyond the paper" 19), the triggers that fire and the service's task state.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/collaboration.hpp"
#include "trigger_gate_text.hpp"

namespace {

namespace cm = hrc_collaboration::msg;
using hrc::collaboration::client::gate_text;
using namespace std::chrono_literals;
constexpr const char* kTool = "hrc-collab-watch";

constexpr const char* kUsage =
    "usage: hrc collab watch [--every S] [--duration S] [--json]\n"
    "Shows what the running collaboration service does, one line per event:\n"
    "  robot 0: group 3 of 9, 50 % (following the human)            a group starts, and every 25 %\n"
    "  robot 0: waiting for 'G2' (group 5), score 1.31 [######|   ]  the lowest score of each second\n"
    "  fired 'G2' (group 5): robot=arm distance=0.82 (lowest score 0.42)\n"
    "  state: mode=Action; command 7 act: ok                          the service's task state\n"
    "The score is the trigger's normalised DTW distance: the group fires where it stays below 1 (the\n"
    "bar's '|') for the confirmation time, unless a gate rejects the match (the line says so: the end\n"
    "of the gesture does not match, or it is too short or long). A gesture that keeps stopping at\n"
    "1.1-1.3 is close: record an example of it, or after a miss 'hrc collab cmd teach_missed'. One dip\n"
    "that low proves little: other motion comes as close about once a minute on real Kinect motion\n"
    "(service README, \"Beyond the paper\" 15, 16, 19).\n"
    "options:\n"
    "  --every S     one score line per robot every S seconds of frame time, [0.1, 60] (default 1)\n"
    "  --duration S  stop after S seconds, [0, 86400]; 0 (default): until Ctrl-C\n"
    "  --json        one JSON object per line instead\n"
    "environment: HRC_DDS, HRC_DOMAIN_ID, HRC_NAMESPACE, HRC_DDS_PROFILE, as for every hrc tool\n"
    "exit codes: 0 done, 2 bad usage, 3 DDS unavailable\n";

double seconds(const hrc_common::msg::Time& t) { return t.sec + t.nanosec * 1e-9; }

/// Nearness bar: 20 cells for scores 3 .. 0, filled from the left as the score falls; '|' is the level.
std::string bar(double score, double level) {
  constexpr int kCells = 20;
  const auto cell = [](double s) { return static_cast<int>(std::lround(kCells * std::clamp(1.0 - s / 3.0, 0.0, 1.0))); };
  const int filled = cell(score), mark = std::clamp(cell(level), 0, kCells - 1);
  std::string out(kCells, ' ');
  for (int k = 0; k < filled; ++k) out[static_cast<std::size_t>(k)] = '#';
  out[static_cast<std::size_t>(mark)] = '|';
  return "[" + out + "]";
}

/// Prints the events, one line each (all callbacks under one mutex: they arrive on DDS threads).
class Watch {
 public:
  Watch(double every_s, bool json) : every_s_(every_s), json_(json) {}

  void on_score(const cm::TriggerScore& s) {
    std::lock_guard<std::mutex> lock(m_);
    auto& w = windows_[s.robot_id];
    const double t = seconds(s.header.stamp);
    if (w.group_step != s.step_index || w.group_name != s.trigger_id || w.task != s.task_id) {  // another group
      if (w.sample) flush(s.robot_id, w);
      w = Window{};
      w.group_step = s.step_index;
      w.group_name = s.trigger_id;
      w.task = s.task_id;
    }
    if (!w.sample || s.score < w.sample->score) w.sample = s;
    if (!w.start) w.start = t;
    w.lowest_in_group = std::min(w.lowest_in_group, static_cast<double>(s.score));
    if (t - *w.start >= every_s_ - 1e-9) flush(s.robot_id, w);
  }

  void on_fired(const cm::TriggerFired& f) {
    std::lock_guard<std::mutex> lock(m_);
    std::optional<double> lowest;
    for (auto& [robot, w] : windows_)
      if (w.group_step == f.step_index && w.group_name == f.trigger_id && w.task == f.task_id &&
          std::isfinite(w.lowest_in_group)) {
        lowest = w.lowest_in_group;
        w = Window{};  // the next group starts afresh
      }
    if (json_) {
      nlohmann::json j{{"event", "fired"}, {"t", seconds(f.header.stamp)}, {"trigger", f.trigger_id},
                       {"group", f.step_index}, {"detail", f.detail}};
      if (lowest) j["lowest_score"] = *lowest;
      print(j.dump());
    } else {
      char low[48] = "";
      if (lowest) std::snprintf(low, sizeof low, " (lowest score %.2f)", *lowest);
      print("fired '" + f.trigger_id + "' (group " + std::to_string(f.step_index) + "): " + f.detail + low);
    }
  }

  void on_progress(const cm::SyncProgress& p) {
    std::lock_guard<std::mutex> lock(m_);
    auto& last = positions_[p.robot_id];
    const int quarter = static_cast<int>(std::floor(p.progress * 4.0f + 1e-4f));
    if (last && last->step_index == p.step_index && last->task_id == p.task_id &&
        static_cast<int>(std::floor(last->progress * 4.0f + 1e-4f)) == quarter)
      return;  // a line at each group change and every 25 %
    last = p;
    const std::string robot = "robot " + std::to_string(p.robot_id);
    if (json_) {
      print(nlohmann::json{{"event", "position"}, {"t", seconds(p.header.stamp)}, {"robot", p.robot_id},
                           {"task", p.task_id}, {"group", p.step_index}, {"groups", p.step_count},
                           {"progress", p.progress}, {"waiting_for_human", p.waiting_for_human}}
                .dump());
    } else if (p.step_index >= p.step_count) {
      print(robot + ": task '" + p.task_id + "' done (" + std::to_string(p.step_count) + " groups)");
    } else {
      const std::string where = robot + ": group " + std::to_string(p.step_index) + " of " + std::to_string(p.step_count);
      print(p.waiting_for_human ? where + ", waiting for the human's gesture"
                                : where + ", " + std::to_string(static_cast<int>(p.progress * 100.0f + 0.5f)) +
                                      " % (following the human)");
    }
  }

  void on_state(const cm::TaskState& s) {
    std::lock_guard<std::mutex> lock(m_);
    if (s.message == last_state_) return;
    last_state_ = s.message;
    print(json_ ? nlohmann::json{{"event", "state"}, {"task", s.task_id}, {"message", s.message}}.dump()
                : "state: " + s.message);
  }

 private:
  struct Window {
    std::optional<cm::TriggerScore> sample;  // the lowest of this window
    std::optional<double> start;             // frame time of its first sample
    double lowest_in_group{INFINITY};        // since the group was first awaited
    std::uint32_t group_step{0};
    std::string group_name, task;
  };

  void flush(std::int32_t robot, Window& w) {
    const auto s = *w.sample;
    w.sample.reset();
    w.start.reset();
    if (json_) {
      print(nlohmann::json{{"event", "score"}, {"t", seconds(s.header.stamp)}, {"robot", robot}, {"trigger", s.trigger_id},
                           {"group", s.step_index}, {"score", s.score}, {"level", s.level}, {"ahead", s.ahead},
                           {"gate", gate_text(s.gate).name}}
                .dump());
      return;
    }
    char line[200];
    std::snprintf(line, sizeof line, "robot %d: %s '%s' (group %u), score %.2f %s%s", robot,
                  s.ahead ? "watching ahead for" : "waiting for", s.trigger_id.c_str(), s.step_index, s.score,
                  bar(s.score, s.level).c_str(), gate_text(s.gate).phrase);
    print(line);
  }

  void print(const std::string& line) { std::cout << line << std::endl; }

  double every_s_;
  bool json_;
  std::mutex m_;
  std::map<std::int32_t, Window> windows_;
  std::map<std::int32_t, std::optional<cm::SyncProgress>> positions_;
  std::string last_state_;
};

}  // namespace

int main(int argc, char** argv) {
  namespace cli = hrc::cli;
  auto a = cli::parse_args(argc, argv, 1, {{"every", true}, {"duration", true}, {"json", false}});
  if (!a) return cli::usage_error(kTool, a.error().message);
  if (a->has("help")) {
    std::cout << kUsage;
    return cli::kOk;
  }
  if (!a->positional.empty()) return cli::usage_error(kTool, "unexpected argument '" + a->positional[0] + "'");
  const auto every = a->get_double("every", 1.0, 0.1, 60.0);
  if (!every) return cli::usage_error(kTool, every.error().message);
  const auto duration = a->get_double("duration", 0.0, 0.0, 86400.0);
  if (!duration) return cli::usage_error(kTool, duration.error().message);

  int code = cli::kOk;
  auto part = cli::make_participant(kTool, code);
  if (!part) return code;
  cli::install_stop_signals();
  Watch watch(*every, a->has("json"));
  namespace qos = hrc::comm::qos;
  auto scores = part->create_subscriber<cm::TriggerScore>(
      "collaboration/trigger_score", qos::event(), [&](const cm::TriggerScore& s, const hrc::comm::SampleInfo&) { watch.on_score(s); });
  auto fired = part->create_subscriber<cm::TriggerFired>(
      "collaboration/trigger", qos::event(), [&](const cm::TriggerFired& f, const hrc::comm::SampleInfo&) { watch.on_fired(f); });
  auto progress = part->create_subscriber<cm::SyncProgress>(
      "collaboration/sync_progress", qos::state_latched(), [&](const cm::SyncProgress& p, const hrc::comm::SampleInfo&) { watch.on_progress(p); });
  auto states = part->create_subscriber<cm::TaskState>(
      "collaboration/task_state", qos::state_latched(), [&](const cm::TaskState& s, const hrc::comm::SampleInfo&) { watch.on_state(s); });
  if (!scores || !fired || !progress || !states) {
    std::cerr << kTool << ": cannot create the DDS endpoints\n";
    return cli::kUnavailable;
  }
  std::cerr << kTool << ": watching the collaboration service on domain " << part->config().domain_id << ", namespace '"
            << part->config().ns << "'" << (*duration > 0 ? " for " + std::to_string(static_cast<int>(*duration)) + " s" : "")
            << " (Ctrl-C to stop)\n";
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(*duration);
  while (!cli::stop_requested() && (*duration <= 0 || std::chrono::steady_clock::now() < until))
    std::this_thread::sleep_for(50ms);
  return cli::kOk;
}
