// The collaboration service as a real process (hrc-collaboration), driven over DDS: authoring from a
// generated take, acting with another take (TriggerFired, SyncProgress), lost tracking, an invalid command,
// teaching a missed trigger, and resuming after SIGKILL from the SQLite store and from PostgreSQL. Frames are
// published at kSpeedUp x real time; the service works on the frames' timestamps (take time), so
// the outcome does not depend on the rate.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "child_process.hpp"
#include "scratch_dir.hpp"
#include "core/recording_draft.hpp"
#include "core/take_generator.hpp"
#include "core/store/sql_connection.hpp"
#include "core/task_store.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/comm/wait.hpp"
#include "hrc_idl/collaboration.hpp"
#include "hrc_idl/perception.hpp"
#include "hrc_idl/robot.hpp"
#include "hrc_idl/system.hpp"
#include "postgres_server.hpp"

namespace {

using namespace std::chrono_literals;
namespace hc = hrc::collaboration;
namespace cm = hrc_collaboration::msg;
namespace qos = hrc::comm::qos;
using hrc::testing::ChildProcess;

double to_s(const hrc_common::msg::Time& t) { return t.sec + t.nanosec * 1e-9; }

constexpr double kSpeedUp = 6.0;        // frames are published 6x faster than recorded
constexpr double kTriggerTolS = 0.5;    // |firing time - labelled end| in take time
constexpr double kCutAfterS1 = 0.6;     // the takes are cut this long after the end of S1
constexpr const char* kScope = "hrc/collaboration";  // the service's part of the store (namespace/name)

/// Two generated takes of one user, cut after S1 (G1, G2, G3 triggers, S1 synchronize).
struct Takes {
  hc::Take author, act;
};

const Takes& takes() {
  static const Takes t = [] {
    hc::GeneratorConfig g;
    g.users = 1;
    g.takes_per_user = 2;
    g.seed = 7;
    auto all = hc::generate_takes(g).value();
    auto cut = [](hc::Take take) {
      double end = 0;
      for (const auto& lg : take.labels.groups)
        if (lg.name == "S1") end = lg.end + kCutAfterS1;
      std::erase_if(take.clip.frames, [&](const hc::MotionFrame& f) { return f.t > end; });
      std::erase_if(take.labels.groups, [&](const hc::LabelGroup& lg) { return lg.end > end; });
      return take;
    };
    return Takes{cut(all[0][0]), cut(all[0][1])};
  }();
  return t;
}

const hc::LabelGroup& label(const hc::Take& take, const std::string& name) {
  for (const auto& lg : take.labels.groups)
    if (lg.name == name) return lg;
  throw std::runtime_error("no label " + name);
}

hrc_common::msg::Time to_time(double s) {
  return {static_cast<std::int32_t>(std::floor(s)), static_cast<std::uint32_t>((s - std::floor(s)) * 1e9)};
}
double seconds(const hrc_common::msg::Time& t) { return t.sec + t.nanosec * 1e-9; }

struct CollabServiceTest : testing::Test {
  int domain = hrc::testing::unique_domain_id(31);
  hrc::testing::ScratchDir dir{"collab_service"};  // the task store and its lock file; removed after the test
  std::filesystem::path db = dir.file("tasks.db");
  std::string database = db.string();  // collaboration.database: this SQLite file, or a PostgreSQL URI
  std::shared_ptr<hrc::comm::Participant> part;
  std::optional<hrc::comm::Publisher<hrc_perception::msg::MotionFrame>> frames;
  std::optional<hrc::comm::Publisher<cm::AuthoringCommand>> commands;
  std::optional<hrc::comm::Subscriber<cm::TriggerFired>> trigger_sub;
  std::optional<hrc::comm::Subscriber<cm::SyncProgress>> progress_sub;
  std::optional<hrc::comm::Subscriber<cm::TriggerScore>> score_sub;
  std::optional<hrc::comm::Subscriber<cm::TaskState>> state_sub;
  std::optional<hrc::comm::Subscriber<hrc_robot::msg::RobotCommand>> robot_sub;
  std::optional<hrc::comm::Subscriber<hrc_system::msg::ServiceEvent>> event_sub;
  std::unique_ptr<ChildProcess> svc;

  std::mutex m;
  std::vector<cm::TriggerFired> fired;
  std::vector<cm::SyncProgress> progress;
  std::vector<cm::TriggerScore> scores;
  std::vector<cm::TaskState> states;
  std::vector<hrc_robot::msg::RobotCommand> robot_cmds;
  std::vector<hrc_system::msg::ServiceEvent> faults;
  std::uint64_t next_id{1};
  std::string frame_source;  // header.source of the published MotionFrames

  template <class T>
  auto collect(std::vector<T>& into) {
    return [this, &into](const T& s, const hrc::comm::SampleInfo&) {
      std::lock_guard<std::mutex> lock(m);
      into.push_back(s);
    };
  }

  void SetUp() override {
    auto cfg = hrc::comm::config_from_environment().value();
    cfg.domain_id = domain;
    cfg.vendor = hrc::comm::Vendor::CycloneDds;
    part = hrc::comm::Participant::create(cfg).value();
    frames.emplace(part->create_publisher<hrc_perception::msg::MotionFrame>("perception/motion_frame", qos::sensor_stream()).value());
    commands.emplace(part->create_publisher<cm::AuthoringCommand>("collaboration/authoring", qos::event()).value());
    trigger_sub.emplace(part->create_subscriber<cm::TriggerFired>("collaboration/trigger", qos::event(), collect(fired)).value());
    progress_sub.emplace(part->create_subscriber<cm::SyncProgress>("collaboration/sync_progress", qos::state_latched(), collect(progress)).value());
    score_sub.emplace(part->create_subscriber<cm::TriggerScore>("collaboration/trigger_score", qos::event(), collect(scores)).value());
    state_sub.emplace(part->create_subscriber<cm::TaskState>("collaboration/task_state", qos::state_latched(), collect(states)).value());
    robot_sub.emplace(part->create_subscriber<hrc_robot::msg::RobotCommand>("robot/command", qos::command(), collect(robot_cmds)).value());
    event_sub.emplace(part->create_subscriber<hrc_system::msg::ServiceEvent>("system/service_event", qos::event(), collect(faults)).value());
  }
  void TearDown() override {
    svc.reset();
  }

  void start_service(const std::vector<std::string>& extra_sets = {}) {
    std::vector<std::string> args{HRC_COLLAB_SERVICE, "--config", HRC_SOURCE_DIR "/services/collaboration/config/default.yaml",
                                  "--set", "collaboration.database=" + database};
    for (const auto& s : extra_sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    svc = std::make_unique<ChildProcess>(
        args,
        std::vector<std::string>{"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS=cyclonedds"});
    // Commands are reliable but volatile: repeat a no-op until it is answered, then the service is
    // matched (frames and commands readers are created together).
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (command("status", {}, "", 0, 300ms)) return;
    }
    FAIL() << "service did not answer\n" << svc->transcript();
  }

  /// Another service process, its log (stderr) read with its stdout. In another DDS domain (a
  /// second cell) by default: in this one, a second process named collaboration stops at once.
  std::unique_ptr<ChildProcess> start_logged_service(const std::vector<std::string>& sets,
                                                     int in_domain = hrc::testing::unique_domain_id(61)) {
    std::string cmd = std::string("exec '") + HRC_COLLAB_SERVICE + "' --config '" + HRC_SOURCE_DIR +
                      "/services/collaboration/config/default.yaml'";
    for (const auto& s : sets) cmd += " --set '" + s + "'";
    return std::make_unique<ChildProcess>(std::vector<std::string>{"/bin/sh", "-c", cmd + " 2>&1"},
                                          std::vector<std::string>{"HRC_DOMAIN_ID=" + std::to_string(in_domain), "HRC_DDS=cyclonedds"});
  }

  /// Reads a child's output to its end (it exits) and returns its exit status.
  static std::optional<int> output_and_status(ChildProcess& p, std::chrono::seconds timeout) {
    for (const auto until = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < until;)
      if (!p.read_line(1s) && p.wait(0ms)) break;
    while (p.read_line(100ms)) {
    }
    return p.wait(5s);
  }

  /// Drains the child's stdout so that it never blocks on a full pipe.
  void drain() {
    while (svc && svc->read_line(0ms)) {
    }
  }

  bool wait_for(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    return hrc::comm::wait_until([&] {
      drain();
      std::lock_guard<std::mutex> lock(m);
      return pred();
    }, timeout);
  }

  /// Sends one authoring command and waits for its TaskState answer; returns it (nullopt on timeout).
  std::optional<cm::TaskState> command(const std::string& action, std::vector<cm::KeyValue> args,
                                       const std::string& task = "", std::uint32_t step = 0,
                                       std::chrono::milliseconds timeout = 5s) {
    cm::AuthoringCommand c;
    c.command_id = next_id++;
    c.op = cm::AuthoringOp::AUTHORING_SET_PARAM;
    c.task_id = task;
    c.step_index = step;
    c.args = std::move(args);
    c.args.push_back({"action", action});
    EXPECT_TRUE(commands->publish(c));
    const std::string head = "command " + std::to_string(c.command_id) + " " + action + ":";
    std::optional<cm::TaskState> answer;
    wait_for([&] {
      for (const auto& s : states)
        if (s.message.find(head) != std::string::npos) answer = s;
      return answer.has_value();
    }, timeout);
    return answer;
  }

  void expect_ok(const std::optional<cm::TaskState>& s, const std::string& what) {
    ASSERT_TRUE(s) << what << ": no answer\n" << svc->transcript();
    EXPECT_NE(s->message.find(": ok"), std::string::npos) << what << ": " << s->message;
  }

  /// One MotionFrame of pose v at take time t (all points at 0, Kinect's "not tracked", if untracked).
  void publish_frame(double t, const hc::Vec9& v, std::size_t seq, bool untracked = false) {
    hrc_perception::msg::MotionFrame msg;
    msg.header.stamp = to_time(t);
    msg.header.source = frame_source;
    msg.frame_seq = seq;
    hrc_perception::msg::TrackedPoint* pts[] = {&msg.head, &msg.left_hand, &msg.right_hand};
    for (int p = 0; p < 3; ++p) pts[p]->position = {v(3 * p), v(3 * p + 1), v(3 * p + 2)};
    if (untracked)
      for (auto* pt : pts) pt->position = {0.0, 0.0, 0.0};
    (void)frames->publish(msg);
  }

  /// Publishes frames [from, to) of a take at kSpeedUp x real time; stops early when `stop` holds.
  /// Frames for which `untracked(t)` holds are sent as a Kinect sends them: all positions zero.
  std::size_t play(const hc::Take& take, std::size_t from, std::size_t to, const std::function<bool()>& stop = {},
                   const std::function<bool(double)>& untracked = {}) {
    const auto start = std::chrono::steady_clock::now();
    const double t0 = take.clip.frames[from].t;
    for (std::size_t k = from; k < to && k < take.clip.size(); ++k) {
      const auto& f = take.clip.frames[k];
      std::this_thread::sleep_until(start + std::chrono::duration<double>((f.t - t0) / kSpeedUp));
      publish_frame(f.t, f.v, k, untracked && untracked(f.t));
      if (k % 64 == 0) drain();
      if (stop) {
        std::lock_guard<std::mutex> lock(m);
        if (stop()) return k + 1;
      }
    }
    return std::min(to, take.clip.size());
  }

  /// Records the author take and groups G1, G2, G3 (trigger) and S1 (synchronize) with robot actions.
  void author_task(const std::string& name) {
    const auto& a = takes().author;
    expect_ok(command("record", {{"robots", "arm"}}, name), "record");
    play(a, 0, a.clip.size());
    expect_ok(command("stop_recording", {}), "stop_recording");
    double prev_end = -1.0;
    for (const auto& lg : a.labels.groups) {
      const bool trig = lg.type == hc::GroupType::Trigger;
      // Adjacent labels share an end point (G3 -> S1): start one frame after the previous group.
      const double start = std::max(lg.start, prev_end + 1.0 / a.clip.rate_hz);
      expect_ok(command("group", {{"type", trig ? "trigger" : "synchronize"}, {"name", lg.name},
                                  {"start_s", std::to_string(start)}, {"end_s", std::to_string(lg.end)}}),
                "group " + lg.name);
      prev_end = lg.end;
    }
    expect_ok(command("assign", {{"command", "hand_over"}, {"waypoints", "0,0,0;0.5,0.2,0.1"}}, "", 1), "assign G2");
    expect_ok(command("assign", {{"command", "carry"}, {"waypoints", "0,0,0;1,1,1;2,2,2"}}, "", 3), "assign S1");
    expect_ok(command("save", {}), "save");
  }

  /// In Action mode: plays the act take from frame `from` (frames where `untracked(t)` holds sent
  /// untracked); G1, G2 and G3 must fire near their labelled ends.
  void play_act_take_and_expect_triggers(std::size_t from = 0, const std::function<bool(double)>& untracked = {}) {
    const auto& b = takes().act;
    play(b, from, b.clip.size(), {}, untracked);
    ASSERT_TRUE(wait_for([&] { return fired.size() >= 3; }, 10s)) << svc->transcript();
    std::lock_guard<std::mutex> lock(m);
    for (const char* g : {"G1", "G2", "G3"}) {
      const auto t = fired_at(g);
      ASSERT_TRUE(t) << g << " did not fire";
      EXPECT_NEAR(*t, label(b, g).end, kTriggerTolS) << g;
    }
  }

  /// SIGKILLs the service, forgets what it published, starts it again on the same database and
  /// waits for its "resumed task 'assembly'" TaskState (into `resumed`).
  void kill_and_restart(std::optional<cm::TaskState>& resumed) {
    svc->kill(SIGKILL);
    ASSERT_TRUE(svc->wait(5s));
    {
      std::lock_guard<std::mutex> lock(m);
      states.clear();
      fired.clear();
      progress.clear();
    }
    ASSERT_NO_FATAL_FAILURE(start_service());
    ASSERT_TRUE(wait_for([&] {
      for (const auto& s : states)
        if (s.message.find("resumed task 'assembly'") != std::string::npos) resumed = s;
      return resumed.has_value();
    }, 5s)) << svc->transcript();
  }

  /// Authors task 'assembly', acts, and plays the act take until `reached` holds; `at` is the
  /// frame it stopped at (a failure, saying `what`, if the take ended first).
  void act_until(const std::function<bool()>& reached, const std::string& what, std::size_t& at) {
    ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
    expect_ok(command("act", {}), "act");
    const auto& b = takes().act;
    at = play(b, 0, b.clip.size(), reached);
    ASSERT_LT(at, b.clip.size()) << what << "\n" << svc->transcript();
  }

  /// The task as the service stored it (nullopt, with the reason as a failure, if it cannot be read).
  std::optional<hc::AuthoredTask> stored_task(const std::string& name) {
    auto store = hc::TaskStore::open(database, kScope);
    EXPECT_TRUE(store) << store.error().message;
    if (!store) return std::nullopt;
    auto task = store->load(name);
    EXPECT_TRUE(task) << task.error().message;
    if (!task) return std::nullopt;
    return std::move(*task);
  }

  /// The task or a state value as the store holds it now, or the error (for waiting on a
  /// condition: the service writes through its own thread).
  hc::Result<hc::AuthoredTask> peek_task(const std::string& name) {
    auto store = hc::TaskStore::open(database, kScope);
    return store ? store->load(name) : hc::Result<hc::AuthoredTask>(store.error());
  }
  hc::Result<std::string> peek_state(const std::string& key) {
    auto store = hc::TaskStore::open(database, kScope);
    return store ? store->meta(key) : hc::Result<std::string>(store.error());
  }

  /// Waits until the store holds the arm at `group` with at least `min_progress` there (the
  /// service writes its position from a thread of its own: a reply to status does not mean it
  /// is stored yet).
  bool arm_stored_at(std::size_t group, double min_progress = 0.0) {
    return hrc::comm::wait_until([&] {
      auto t = peek_task("assembly");
      return t && t->current_group[0] == group && t->current_progress[0] >= min_progress;
    }, 5s);
  }

  /// `hrc collab cmd ARGS` as a user runs it (stdout and stderr), on this test's domain or another.
  struct CmdRun {
    int code;
    std::string output;
  };
  CmdRun collab_cmd(const std::string& args, std::optional<int> on_domain = std::nullopt) {
    ChildProcess p({"/bin/sh", "-c", std::string("exec '") + HRC_COLLAB_CMD + "' " + args + " 2>&1"},
                   {"HRC_DOMAIN_ID=" + std::to_string(on_domain.value_or(domain)), "HRC_DDS=cyclonedds"});
    while (p.read_line(20s)) {
    }
    const auto st = p.wait(5s);
    return {st ? *st : -1, p.transcript()};
  }

  /// Whether a TaskState so far says `text` (in that phase, if given). Call with `m` held.
  bool has_state(const char* text, std::optional<cm::TaskPhase> phase = std::nullopt) const {
    for (const auto& st : states)
      if (st.message.find(text) != std::string::npos && (!phase || st.phase == *phase)) return true;
    return false;
  }
  /// The highest progress reported in S1 so far (-1 before S1). Call with `m` held.
  float s1_progress() {
    float p = -1.0f;
    if (const auto s1 = step_of("S1"))
      for (const auto& sp : progress)
        if (sp.step_index == *s1) p = std::max(p, sp.progress);
    return p;
  }

  /// Full-sequence index of a group, from the TaskState reports ("active_step").
  std::optional<std::uint32_t> step_of(const std::string& group) {
    for (const auto& s : states)
      if (s.active_step == group) return s.step_index;
    return std::nullopt;
  }
  std::optional<double> fired_at(const std::string& group) {
    for (const auto& f : fired)
      if (f.trigger_id == group) return seconds(f.header.stamp);
    return std::nullopt;
  }
};

TEST_F(CollabServiceTest, AuthorOverDdsThenActFiresTriggersAndSynchronizes) {
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  auto s = command("act", {});
  expect_ok(s, "act");
  EXPECT_EQ(s->phase, cm::TaskPhase::TASK_RUNNING);
  EXPECT_EQ(s->task_id, "assembly");
  ASSERT_NO_FATAL_FAILURE(play_act_take_and_expect_triggers());

  std::lock_guard<std::mutex> lock(m);
  const auto s1 = step_of("S1");
  ASSERT_TRUE(s1) << "S1 was never active";
  std::vector<float> p;
  for (const auto& sp : progress)
    if (sp.step_index == *s1) p.push_back(sp.progress);
  ASSERT_GT(p.size(), 20u);
  for (std::size_t k = 1; k < p.size(); ++k) EXPECT_GE(p[k], p[k - 1]) << "at " << k;
  EXPECT_GE(p.back(), 0.9f);
  // Robot commands: set-points while S1 runs (carry), and the start of G2's action (hand_over).
  bool carry = false, hand_over = false;
  for (const auto& rc : robot_cmds) {
    carry = carry || (rc.header.frame_id == "carry" && rc.kind == hrc_robot::msg::RobotCommandKind::ROBOT_CMD_MOVE_JOINTS);
    hand_over = hand_over || (rc.header.frame_id == "hand_over" && rc.kind == hrc_robot::msg::RobotCommandKind::ROBOT_CMD_FOLLOW_TRAJECTORY);
  }
  EXPECT_TRUE(carry);
  EXPECT_TRUE(hand_over);

  // TriggerScore: while each Trigger group is awaited, at most about 10 samples a second of frame
  // time, above the level while the human does something else, and below it where it fires.
  for (const char* g : {"G1", "G2", "G3"}) {
    std::vector<const cm::TriggerScore*> of;
    for (const auto& sc : scores)
      if (sc.trigger_id == g && sc.robot_id == 0) of.push_back(&sc);
    ASSERT_GT(of.size(), 3u) << g;
    float lowest = 100.0f, highest = 0.0f;
    for (std::size_t k = 0; k < of.size(); ++k) {
      lowest = std::min(lowest, of[k]->score);
      highest = std::max(highest, of[k]->score);
      EXPECT_EQ(of[k]->task_id, "assembly");
      EXPECT_EQ(of[k]->level, 1.0f);
      if (const auto idx = step_of(g)) { EXPECT_EQ(of[k]->step_index, *idx) << g; }
      if (k + 2 < of.size()) {  // the last sample of a group comes out when it fires
        EXPECT_GE(to_s(of[k + 1]->header.stamp) - to_s(of[k]->header.stamp), 0.09) << g << " sample " << k;
      }
    }
    std::printf("TriggerScore %s: %zu samples, lowest %.2f, highest %.2f\n", g, of.size(), lowest, highest);
    EXPECT_LT(lowest, 1.0f) << g << " fired at a score below the level";
    EXPECT_GT(highest, 1.0f) << g << " was not the gesture all the time";
  }
}

TEST_F(CollabServiceTest, EachRobotsPositionIsLatchedStateOnSyncProgress) {
  // A display or robot adapter that connects in the middle of a task gets every robot's group at
  // once: waiting for the human's gesture in a Trigger group, following in a Synchronize group,
  // and past the last group when done.
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t at = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] { return step_of("G3").has_value(); }, "G3 never became active", at));
  const auto& b = takes().act;
  ASSERT_TRUE(command("status", {}));  // every frame sent so far is handled
  std::uint32_t g3 = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    g3 = *step_of("G3");
  }

  std::mutex lm;
  std::vector<cm::SyncProgress> late;
  auto late_sub = part->create_subscriber<cm::SyncProgress>("collaboration/sync_progress", qos::state_latched(),
      [&](const cm::SyncProgress& sp, const hrc::comm::SampleInfo&) {
        std::lock_guard<std::mutex> lock(lm);
        late.push_back(sp);
      }).value();
  ASSERT_TRUE(hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(lm);
    return !late.empty();
  }, 5s)) << "nothing latched";
  {
    std::lock_guard<std::mutex> lock(lm);
    EXPECT_EQ(late.front().robot_id, 0);
    EXPECT_EQ(late.front().task_id, "assembly");
    EXPECT_EQ(late.front().step_index, g3) << "the group the arm is in";
    EXPECT_TRUE(late.front().waiting_for_human) << "G3 waits for the gesture";
    EXPECT_EQ(late.front().progress, 0.0f);
  }

  play(b, at, b.clip.size());
  ASSERT_TRUE(wait_for([&] {
    for (const auto& sp : progress)
      if (sp.step_count > 0 && sp.step_index == sp.step_count) return true;
    return false;
  }, 10s)) << "no position past the last group\n" << svc->transcript();
  std::lock_guard<std::mutex> lock(m);
  const auto s1 = step_of("S1");
  ASSERT_TRUE(s1);
  bool following = false;
  for (const auto& sp : progress) {
    if (sp.step_index == *s1 && sp.progress > 0.3f) following = following || !sp.waiting_for_human;
    if (sp.step_index == sp.step_count) {
      EXPECT_EQ(sp.progress, 1.0f);
      EXPECT_FALSE(sp.waiting_for_human);
    }
  }
  EXPECT_TRUE(following) << "in S1 the arm follows, it does not wait";
}

TEST_F(CollabServiceTest, LostTrackingPausesTheTaskAndTheNextTriggerStillFires) {
  // No frame arrives after act: the watchdog reports it (task paused), and the first frame ends it.
  // Then the tracker loses the user for the 1.2 s before G2 starts (all-zero points); the service
  // reports it with the task paused, then the return, and G1, G2, G3 fire as without the gap.
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  expect_ok(command("act", {}), "act");
  ASSERT_TRUE(wait_for([&] { return has_state("no motion frames for", cm::TaskPhase::TASK_PAUSED); }, 5s)) << svc->transcript();
  const auto& b = takes().act;
  play(b, 0, 3);
  ASSERT_TRUE(wait_for([&] { return has_state("motion frames resumed", cm::TaskPhase::TASK_RUNNING); }, 5s)) << svc->transcript();
  const double g2 = label(b, "G2").start;
  ASSERT_GT(g2 - 1.2, label(b, "G1").end);
  ASSERT_NO_FATAL_FAILURE(play_act_take_and_expect_triggers(3, [&](double t) { return t >= g2 - 1.2 && t < g2; }));
  std::lock_guard<std::mutex> lock(m);
  std::optional<cm::TaskState> lost, back;
  for (const auto& st : states) {
    if (!lost && st.message.find("tracking lost: no tracked frame") != std::string::npos) lost = st;
    if (!back && st.message.find("tracking restored at t=") != std::string::npos) back = st;
  }
  ASSERT_TRUE(lost) << svc->transcript();
  ASSERT_TRUE(back) << svc->transcript();
  EXPECT_EQ(lost->phase, cm::TaskPhase::TASK_PAUSED);
  EXPECT_EQ(back->phase, cm::TaskPhase::TASK_RUNNING);
  EXPECT_NE(back->message.find("after 1.2"), std::string::npos) << back->message;
  // No TriggerFired is stamped inside the gap.
  for (const auto& f : fired) EXPECT_FALSE(seconds(f.header.stamp) > g2 - 1.2 && seconds(f.header.stamp) < g2) << f.trigger_id;
}

TEST_F(CollabServiceTest, OnlyTheConfiguredTrackersFramesAreUsed) {
  // collaboration.source=mocap: the act take sent by another publisher fires nothing; sent by
  // mocap, it fires G1, G2 and G3.
  ASSERT_NO_FATAL_FAILURE(start_service({"collaboration.source=mocap"}));
  frame_source = "mocap";
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  expect_ok(command("act", {}), "act");
  const auto& b = takes().act;
  frame_source = "vision";
  play(b, 0, b.clip.size());
  ASSERT_TRUE(command("status", {}));  // every frame sent so far is handled by now
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(fired.empty()) << fired.size() << " firings from another tracker's frames";
  }
  frame_source = "mocap";
  ASSERT_NO_FATAL_FAILURE(play_act_take_and_expect_triggers());
}

TEST_F(CollabServiceTest, InvalidAuthoringCommandIsAnErrorAndLeavesTheTaskUnchanged) {
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  auto before = command("status", {});
  ASSERT_TRUE(before);
  // Ungroup a group that does not exist, a group past the clip's end, an overlap, an unknown action.
  auto bad = command("ungroup", {}, "", 99);
  ASSERT_TRUE(bad);
  EXPECT_NE(bad->message.find("out_of_range"), std::string::npos) << bad->message;
  const auto& g3 = label(takes().author, "G3");
  auto past = command("group", {{"start_s", "1"}, {"end_s", "999"}});
  ASSERT_TRUE(past);
  EXPECT_NE(past->message.find("out_of_range"), std::string::npos) << past->message;
  auto overlap = command("group", {{"start_s", std::to_string(g3.start)}, {"end_s", std::to_string(g3.end)}});
  ASSERT_TRUE(overlap);
  EXPECT_NE(overlap->message.find("overlap"), std::string::npos) << overlap->message;
  auto unknown = command("fly", {});
  ASSERT_TRUE(unknown);
  EXPECT_NE(unknown->message.find("unknown action"), std::string::npos) << unknown->message;
  ASSERT_TRUE(wait_for([&] { return faults.size() >= 4; }, 5s)) << faults.size();
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_EQ(faults.size(), 4u);
    EXPECT_EQ(faults[0].kind, hrc_system::msg::ServiceEventKind::SERVICE_EVENT_FAULT);
    EXPECT_EQ(faults[0].name, "collaboration");
    EXPECT_NE(faults[0].detail.find("ungroup: out_of_range"), std::string::npos) << faults[0].detail;
  }
  auto after = command("status", {});
  ASSERT_TRUE(after);
  EXPECT_EQ(after->task_id, before->task_id);
  EXPECT_EQ(after->step_count, before->step_count);
  EXPECT_NE(after->message.find("mode=Observation"), std::string::npos) << after->message;
  // Still usable: the task acts after the errors.
  expect_ok(command("act", {}), "act after errors");
}

TEST_F(CollabServiceTest, RecordedExampleOfATriggerIsStoredAndActs) {
  // One more performance of G2 (the act take's, as a user would repeat the gesture) is recorded as
  // an example of G2; one for S1 is refused. The saved task holds the example, and it acts.
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  const auto& b = takes().act;
  const auto& g2 = label(b, "G2");
  expect_ok(command("record_example", {{"robot", "arm"}}, "", 1), "record_example G2");
  play(b, b.clip.index_at(g2.start), b.clip.index_at(g2.end) + 1);
  expect_ok(command("stop_recording", {}), "stop_recording (example)");
  auto sync = command("record_example", {}, "", 3);
  ASSERT_TRUE(sync);
  EXPECT_NE(sync->message.find("invalid_argument"), std::string::npos) << sync->message;
  EXPECT_NE(sync->message.find("mode=Observation"), std::string::npos) << sync->message;
  expect_ok(command("save", {}), "save");
  {
    const auto task = stored_task("assembly");
    ASSERT_TRUE(task);
    const auto& groups = task->robots[0].groups();
    ASSERT_EQ(groups[1].name, "G2");
    ASSERT_EQ(groups[1].examples.size(), 1u);
    // Published at 6x real time and resampled to the clip rate: about the labelled length.
    EXPECT_NEAR(static_cast<double>(groups[1].examples[0].size()), (g2.end - g2.start) * task->clip.rate_hz, 8.0);
    EXPECT_TRUE(groups[0].examples.empty());
  }
  expect_ok(command("act", {}), "act");
  play_act_take_and_expect_triggers();
}

TEST_F(CollabServiceTest, TeachMissedFiresTheAwaitedTriggerAndStoresThePerformance) {
  // Acting, the user has performed 60 % of G1 (the detector waits for the gesture's end) and says
  // "missed": G1 fires now, the performance located in the recent frames is stored with the task
  // as an example of G1, the user undoes it (clear_examples example=1, still acting), and the rest
  // of the take still fires G2 and G3.
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  expect_ok(command("act", {}), "act");
  const auto& b = takes().act;
  const auto& g1 = label(b, "G1");
  const std::size_t cut = b.clip.index_at(g1.start + 0.6 * (g1.end - g1.start));
  play(b, 0, cut);
  ASSERT_TRUE(command("status", {}));  // the frames sent so far are handled
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_FALSE(fired_at("G1")) << "G1 fired before the gesture's end";
  }
  const auto too_far = command("teach_missed", {{"robot", "arm"}, {"within", "45"}});  // refused: nothing fires
  ASSERT_TRUE(too_far);
  EXPECT_NE(too_far->message.find("argument 'within' is 45, allowed range (0, 30] s"), std::string::npos) << too_far->message;
  expect_ok(command("teach_missed", {{"robot", "arm"}}), "teach_missed");
  ASSERT_TRUE(wait_for([&] { return fired_at("G1").has_value(); }, 5s)) << svc->transcript();
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_NEAR(*fired_at("G1"), b.clip.frames[cut - 1].t, 0.1);
    bool noted = false;
    for (const auto& st : states)  // the command's answer says what was stored and how to undo it
      noted = noted || (st.message.find("teach_missed: ok; stored as example 1 of group 'G1'") != std::string::npos &&
                        st.message.find("to undo: clear_examples step_index=0 example=1") != std::string::npos);
    EXPECT_TRUE(noted) << svc->transcript();
  }
  {
    // Acting, the task goes to the store from the service's writer thread: wait for it.
    ASSERT_TRUE(hrc::comm::wait_until([&] {
      auto t = peek_task("assembly");
      return t && !t->robots[0].groups().empty() && !t->robots[0].groups()[0].examples.empty();
    }, 5s)) << svc->transcript();
    const auto task = stored_task("assembly");
    ASSERT_TRUE(task);
    const auto& groups = task->robots[0].groups();
    ASSERT_EQ(groups[0].name, "G1");
    ASSERT_EQ(groups[0].examples.size(), 1u);
    EXPECT_GE(static_cast<double>(groups[0].examples[0].size()), 0.4 * static_cast<double>(groups[0].size()));
  }
  // Undone while acting: example 2 does not exist, example 1 is dropped and the store follows.
  const auto no_such = command("clear_examples", {{"robot", "arm"}, {"example", "2"}}, "", 0);
  ASSERT_TRUE(no_such);
  EXPECT_NE(no_such->message.find("there is no example 2"), std::string::npos) << no_such->message;
  const auto dropped = command("clear_examples", {{"robot", "arm"}, {"example", "1"}}, "", 0);
  ASSERT_TRUE(dropped);
  EXPECT_NE(dropped->message.find("clear_examples: ok; dropped example 1 of group 'G1' (0 left)"), std::string::npos)
      << dropped->message;
  ASSERT_TRUE(hrc::comm::wait_until([&] {
    auto t = peek_task("assembly");
    return t && !t->robots[0].groups().empty() && t->robots[0].groups()[0].examples.empty();
  }, 5s)) << svc->transcript();
  play(b, cut, b.clip.size());
  ASSERT_TRUE(wait_for([&] { return fired_at("G2").has_value() && fired_at("G3").has_value(); }, 10s)) << svc->transcript();
  std::lock_guard<std::mutex> lock(m);
  EXPECT_NEAR(*fired_at("G2"), label(b, "G2").end, kTriggerTolS);
  EXPECT_NEAR(*fired_at("G3"), label(b, "G3").end, kTriggerTolS);
}

TEST_F(CollabServiceTest, ResumesAtTheSavedGroupAfterSigkill) {
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t stopped = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] { return fired_at("G2").has_value(); }, "G2 never fired", stopped));
  const auto& b = takes().act;
  auto last = command("status", {});  // every frame sent so far is handled by now
  ASSERT_TRUE(last);
  const auto expected = last->step_index;
  EXPECT_EQ(last->phase, cm::TaskPhase::TASK_RUNNING);
  ASSERT_TRUE(wait_for([&] { return step_of("G2") && *step_of("G2") < expected; }, 1s));
  ASSERT_TRUE(arm_stored_at(expected));

  std::optional<cm::TaskState> resumed;
  ASSERT_NO_FATAL_FAILURE(kill_and_restart(resumed));
  EXPECT_EQ(resumed->task_id, "assembly");
  EXPECT_EQ(resumed->step_index, expected);
  EXPECT_EQ(resumed->phase, cm::TaskPhase::TASK_RUNNING);
  EXPECT_NE(resumed->message.find("arm at group " + std::to_string(expected)), std::string::npos) << resumed->message;

  // It continues: the rest of the take fires G3 (and not G1/G2 again) and runs S1.
  play(b, stopped, b.clip.size());
  ASSERT_TRUE(wait_for([&] { return fired_at("G3").has_value() && step_of("S1").has_value(); }, 10s)) << svc->transcript();
  std::lock_guard<std::mutex> lock(m);
  EXPECT_NEAR(*fired_at("G3"), label(b, "G3").end, kTriggerTolS);
  EXPECT_FALSE(fired_at("G1"));
  EXPECT_FALSE(fired_at("G2"));
}

TEST_F(CollabServiceTest, AStandbyInTheSameCellResumesTheTaskWhenTheActingServiceIsKilled) {
  // Failover in one cell: a second collaboration process with service.standby waits as STANDBY
  // (it opens no store and takes no instance) while the first acts. SIGKILL the first: the
  // standby takes over once its heartbeats are stale, takes the instance the crash freed and
  // resumes the task at the stored group; the rest of the take fires the next trigger.
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t stopped = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] { return fired_at("G2").has_value(); }, "G2 never fired", stopped));
  const auto& b = takes().act;
  auto last = command("status", {});
  ASSERT_TRUE(last);
  const auto expected = last->step_index;
  ASSERT_TRUE(arm_stored_at(expected));

  auto standby = start_logged_service({"collaboration.database=" + database, "service.standby=true"}, domain);
  std::optional<std::string> waiting;
  for (const auto until = std::chrono::steady_clock::now() + 20s; !waiting && std::chrono::steady_clock::now() < until;) {
    drain();
    if (auto l = standby->read_line(200ms); l && l->find("standby: service 'collaboration' runs as pid " +
                                                          std::to_string(svc->pid())) != std::string::npos)
      waiting = l;
  }
  ASSERT_TRUE(waiting) << standby->transcript();
  EXPECT_EQ(standby->transcript().find("task database"), std::string::npos) << "a standby opens no store\n"
                                                                             << standby->transcript();
  expect_ok(command("status", {}), "the acting service still answers");

  svc->kill(SIGKILL);
  ASSERT_TRUE(svc->wait(5s));
  const auto killed = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(m);
    states.clear();
    fired.clear();
    progress.clear();
  }
  svc = std::move(standby);
  std::optional<cm::TaskState> resumed;
  ASSERT_TRUE(wait_for([&] {
    for (const auto& st : states)
      if (st.message.find("resumed task 'assembly'") != std::string::npos) resumed = st;
    return resumed.has_value();
  }, 20s)) << svc->transcript();
  std::printf("the standby resumed the task %.1f s after the acting service was killed\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count());
  EXPECT_EQ(resumed->step_index, expected);
  EXPECT_EQ(resumed->phase, cm::TaskPhase::TASK_RUNNING);
  EXPECT_TRUE(wait_for([&] { return svc->transcript().find("taking over as service 'collaboration'") != std::string::npos; },
                       5s)) << svc->transcript();
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline && !command("status", {}, "", 0, 300ms)) {
  }

  play(b, stopped, b.clip.size());
  ASSERT_TRUE(wait_for([&] { return fired_at("G3").has_value(); }, 10s)) << svc->transcript();
  std::lock_guard<std::mutex> lock(m);
  EXPECT_NEAR(*fired_at("G3"), label(b, "G3").end, kTriggerTolS);
  EXPECT_FALSE(fired_at("G2"));
}

TEST_F(CollabServiceTest, ResumesInsideTheSynchronizeGroupAfterSigkill) {
  // SIGKILL when S1 (carry) is past half way. After the restart S1 resumes at its stored progress
  // (the service stores it every 0.05), so the robot's set-points do not go back to the start.
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t stopped = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] { return s1_progress() >= 0.5f; }, "S1 never reached 0.5", stopped));
  const auto& b = takes().act;
  ASSERT_TRUE(command("status", {}));  // every frame sent so far is handled by now
  float before = 0.0f;
  std::uint32_t s1 = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    before = s1_progress();
    s1 = *step_of("S1");
  }
  ASSERT_TRUE(arm_stored_at(s1, before - 0.05 - 1e-4));
  std::optional<cm::TaskState> resumed;
  ASSERT_NO_FATAL_FAILURE(kill_and_restart(resumed));
  EXPECT_EQ(resumed->step_index, s1);
  EXPECT_NE(resumed->message.find("(progress 0."), std::string::npos) << resumed->message;

  play(b, stopped, b.clip.size());
  ASSERT_TRUE(wait_for([&] {
    for (const auto& sp : progress)
      if (sp.step_index == s1 && sp.progress >= 0.9f) return true;
    return false;
  }, 10s)) << svc->transcript();
  std::lock_guard<std::mutex> lock(m);
  std::vector<float> after;
  for (const auto& sp : progress)
    if (sp.step_index == s1) after.push_back(sp.progress);
  ASSERT_FALSE(after.empty());
  EXPECT_GE(after.front(), before - 0.05f - 1e-4f) << "S1 restarted from " << after.front() << ", it was at " << before;
  for (std::size_t k = 1; k < after.size(); ++k) EXPECT_GE(after[k], after[k - 1]) << k;
}

TEST_F(CollabServiceTest, ARecordingInterruptedBySigkillIsRecovered) {
  // SIGKILL in the middle of recording a demonstration: the service keeps a draft of it in the
  // store (every 2 s), starts again with it in Observation mode, and it can be grouped and acted.
  ASSERT_NO_FATAL_FAILURE(start_service());
  const auto& a = takes().author;
  expect_ok(command("record", {{"robots", "arm"}}, "interrupted"), "record");
  play(a, 0, a.clip.size());
  const auto draft_frames = [&]() -> std::size_t {
    auto text = peek_state("recording_draft");
    auto draft = text ? hc::draft_from_json(*text) : hc::Result<hc::RecordingDraft>(text.error());
    return draft ? draft->frames.size() : 0;
  };
  ASSERT_TRUE(hrc::comm::wait_until([&] { return draft_frames() == a.clip.size(); }, 10s))
      << "the draft holds " << draft_frames() << " of " << a.clip.size() << " frames\n" << svc->transcript();
  svc->kill(SIGKILL);
  ASSERT_TRUE(svc->wait(5s));
  {
    std::lock_guard<std::mutex> lock(m);
    states.clear();
  }
  ASSERT_NO_FATAL_FAILURE(start_service());
  ASSERT_TRUE(wait_for([&] { return has_state("recovered the recording of 'interrupted' after a restart"); }, 5s))
      << svc->transcript();
  const auto& g1 = label(a, "G1");
  expect_ok(command("group", {{"type", "trigger"}, {"name", "G1"}, {"start_s", std::to_string(g1.start)},
                              {"end_s", std::to_string(g1.end)}}),
            "group G1 on the recovered clip");
  expect_ok(command("save", {}), "save");
  ASSERT_TRUE(hrc::comm::wait_until([&] { return draft_frames() == 0; }, 5s)) << "the draft goes once the task is saved";
  const auto task = stored_task("interrupted");
  ASSERT_TRUE(task);
  EXPECT_NEAR(task->clip.duration(), a.clip.duration(), 0.05);
}

TEST_F(CollabServiceTest, TheCommandLineClientAuthorsAndActs) {
  // hrc collab cmd: record, group, act from a shell; G1 then fires. Refusals and a missing
  // service are exit codes with the service's (or the tool's) reason.
  ASSERT_NO_FATAL_FAILURE(start_service());
  const auto& a = takes().author;
  auto r = collab_cmd("record task_id=shell robots=arm");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("record: ok"), std::string::npos) << r.output;
  play(a, 0, a.clip.size());
  ASSERT_EQ(collab_cmd("stop_recording").code, 0);
  const auto& g1 = label(a, "G1");
  r = collab_cmd("group type=trigger name=G1 robot=arm start_s=" + std::to_string(g1.start) + " end_s=" + std::to_string(g1.end));
  ASSERT_EQ(r.code, 0) << r.output;
  r = collab_cmd("group type=trigger name=late robot=arm start_s=900 end_s=901");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("group: "), std::string::npos) << r.output;
  r = collab_cmd("frob");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown action 'frob'"), std::string::npos) << r.output;
  EXPECT_EQ(collab_cmd("step_index=x status").code, 2);
  // hrc collab watch: the act as it happens, how near G1 came each second, and its firing.
  ChildProcess watch({"/bin/sh", "-c", std::string("exec '") + HRC_COLLAB_WATCH + "' --every 0.5 2>&1"},
                     {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS=cyclonedds"});
  ASSERT_TRUE(watch.wait_for_text("watching the collaboration service on domain " + std::to_string(domain), 10s))
      << watch.transcript();
  ASSERT_EQ(collab_cmd("act").code, 0);
  const auto& b = takes().act;
  play(b, 0, b.clip.size());
  ASSERT_TRUE(wait_for([&] { return fired_at("G1").has_value(); }, 10s)) << svc->transcript();
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_NEAR(*fired_at("G1"), label(b, "G1").end, kTriggerTolS);
  }
  ASSERT_TRUE(watch.wait_for_text("fired 'G1' (group ", 10s)) << watch.transcript();
  EXPECT_NE(watch.transcript().find("state: mode=Action; command "), std::string::npos) << watch.transcript();
  EXPECT_NE(watch.transcript().find(" for 'G1' (group "), std::string::npos) << "score lines\n" << watch.transcript();
  EXPECT_NE(watch.transcript().find("): robot=arm distance="), std::string::npos) << watch.transcript();
  const auto fired_line = watch.transcript().find("fired 'G1'");
  const auto lowest = watch.transcript().find("(lowest score 0.", fired_line);
  EXPECT_NE(lowest, std::string::npos) << "it fired below the level\n" << watch.transcript();
  watch.kill(SIGINT);
  EXPECT_EQ(watch.wait(5s), 0) << watch.transcript();
  r = collab_cmd("status");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("status: ok; at start: no task loaded"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("robot 0: done ("), std::string::npos) << "where the arm is\n" << r.output;
  const int empty_domain = hrc::testing::unique_domain_id(32);  // leased: nobody else is there
  r = collab_cmd("status --timeout 1", empty_domain);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no collaboration service answers on domain " + std::to_string(empty_domain)), std::string::npos)
      << r.output;
}

TEST_F(CollabServiceTest, TheRecorderWritesTheTrackersFramesAsATakeAndKeepsThemWhenKilled) {
  // hrc collab record: the frames published on perception/motion_frame become a take CSV that
  // reads back as the take played (from its first frame, untracked frames untracked); a recorder
  // killed by SIGKILL leaves a take of what it flushed; --source keeps one tracker's frames.
  const auto& a = takes().author;
  const auto record = [&](const std::string& args) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{"/bin/sh", "-c", std::string("exec '") + HRC_COLLAB_RECORD + "' " + args + " 2>&1"},
        std::vector<std::string>{"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS=cyclonedds"});
  };
  const auto lost = [&](double t) { return t >= a.clip.frames[50].t && t <= a.clip.frames[59].t; };
  const std::string file = dir.file("take.csv");
  auto rec = record("--out '" + file + "' --frames 300");
  ASSERT_TRUE(rec->wait_for_text("recording rt/hrc/perception/motion_frame on domain " + std::to_string(domain), 10s))
      << rec->transcript();
  ASSERT_TRUE(frames->wait_for_matched(1, 10s));
  play(a, 0, 400, {}, lost);
  EXPECT_TRUE(rec->wait_for_text("recorded " + file + ": 300 frames, ", 10s)) << rec->transcript();
  ASSERT_EQ(rec->wait(10s), 0) << rec->transcript();
  const auto matches_the_take = [&](const hc::MotionClip& clip) {  // each row is the take's frame at its time
    std::size_t k0 = 0;  // the first row's frame (frame 0 unless the best-effort stream lost it)
    while (k0 < 20 && (clip.frames[0].v - a.clip.frames[k0].v).cwiseAbs().maxCoeff() > 1e-5) ++k0;
    std::size_t k = k0, untracked = 0;
    for (const auto& f : clip.frames) {
      while (k < a.clip.size() && a.clip.frames[k].t - a.clip.frames[k0].t < f.t - 1e-4) ++k;
      if (k == a.clip.size() || std::abs(a.clip.frames[k].t - a.clip.frames[k0].t - f.t) > 1e-4) return false;
      if (!f.v.allFinite()) {
        ++untracked;
        if (!lost(a.clip.frames[k].t)) return false;
      } else if ((f.v - a.clip.frames[k].v).cwiseAbs().maxCoeff() > 1e-5) {
        return false;
      }
    }
    return untracked > 0;
  };
  auto clip = hc::read_take_csv(file);
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->size(), 300u);
  EXPECT_TRUE(matches_the_take(*clip)) << "every row is the take's frame at that time";

  rec = record("--out '" + file + "'");
  EXPECT_TRUE(rec->wait_for_text(file + " exists; it is kept (--force overwrites it)", 10s)) << rec->transcript();
  EXPECT_EQ(rec->wait(5s), 2) << rec->transcript();
  rec = record("--out '" + file + "' --force");
  ASSERT_TRUE(rec->wait_for_text("recording rt/", 10s)) << rec->transcript();
  ASSERT_TRUE(frames->wait_for_matched(1, 10s));
  play(a, 0, 200, {}, lost);
  const auto rows = [&] {
    std::ifstream in(file);
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n > 0 ? n - 1 : 0;
  };
  ASSERT_TRUE(wait_for([&] { return rows() >= 190; }, 5s)) << "flushed while it runs: " << rows() << " rows";
  rec->kill(SIGKILL);
  (void)rec->wait(5s);
  clip = hc::read_take_csv(file);
  ASSERT_TRUE(clip) << "a killed recorder leaves a take: " << clip.error().message;
  EXPECT_GE(clip->size(), 190u);
  EXPECT_TRUE(matches_the_take(*clip));

  frame_source = "camera";  // another tracker
  rec = record("--out '" + dir.file("none.csv") + "' --source mocap --wait 1");
  ASSERT_TRUE(rec->wait_for_text("recording rt/", 10s)) << rec->transcript();
  ASSERT_TRUE(frames->wait_for_matched(1, 10s));
  play(a, 0, 200);
  EXPECT_TRUE(rec->wait_for_text("no frame on rt/hrc/perception/motion_frame from source 'mocap' within 1 s", 10s))
      << rec->transcript();
  EXPECT_EQ(rec->wait(10s), 1) << rec->transcript();
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.csv"))) << "nothing recorded, no file";
}

TEST_F(CollabServiceTest, StatusSaysHowNearTheGestureTheRobotWaitsForIs) {
  // Acting until the arm waits in G1, then the user stands still (frames keep coming): hrc collab
  // cmd status says where the arm is, the latest TriggerScore of G1 and why it does not fire.
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t at = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] {
    return std::any_of(progress.begin(), progress.end(), [](const cm::SyncProgress& p) { return p.waiting_for_human; });
  }, "the arm never waited for a gesture", at));
  const auto& still = takes().act.clip.frames[at - 1];
  ChildProcess status({"/bin/sh", "-c", std::string("exec '") + HRC_COLLAB_CMD + "' status 2>&1"},
                      {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_DDS=cyclonedds"});
  double t = still.t;
  for (const auto until = std::chrono::steady_clock::now() + 10s; !status.wait(0ms) && std::chrono::steady_clock::now() < until;) {
    t += 1.0 / 30.0;
    publish_frame(t, still.v, at++);
    status.read_line(33ms);
  }
  while (status.read_line(1s)) {
  }
  EXPECT_EQ(status.wait(5s), 0) << status.transcript();
  const auto& out = status.transcript();
  const auto line = out.find("robot 0: group ");
  ASSERT_NE(line, std::string::npos) << out;
  const auto score_at = out.find(", waiting for the human's gesture 'G1' (score ", line);
  ASSERT_NE(score_at, std::string::npos) << out;
  EXPECT_NE(out.find("; it fires below 1.00)", line), std::string::npos) << out;
  // Holding G1's first pose matches much of G1 (0.88), but not its end: the end gate says so.
  const double score = std::stod(out.substr(score_at + std::strlen(", waiting for the human's gesture 'G1' (score ")));
  EXPECT_LT(score, 1.0) << out;
  EXPECT_NE(out.find(", but the end of the gesture does not match", line), std::string::npos) << out;
  std::lock_guard<std::mutex> lock(m);
  EXPECT_FALSE(fired_at("G1").has_value()) << "standing still is not the gesture";
}

TEST_F(CollabServiceTest, AStoreThatCannotBeReachedAtStartIsAClearExit) {
  // No server at that socket: the service exits 1 (a launcher restarts it with back-off), naming
  // the key and the location without the password.
  auto bad = start_logged_service({"collaboration.database=postgresql://hrc:s3cret@/hrc?host=/nonexistent-socket-dir"});
  const auto status = output_and_status(*bad, 10s);
  ASSERT_TRUE(status) << bad->transcript();
  EXPECT_EQ(*status, 1) << bad->transcript();
  const auto& out = bad->transcript();
  EXPECT_NE(out.find("postgresql://hrc:***@/hrc?host=/nonexistent-socket-dir: cannot connect"), std::string::npos) << out;
  EXPECT_NE(out.find("(collaboration.database)"), std::string::npos) << out;
  EXPECT_EQ(out.find("s3cret"), std::string::npos) << out;
}

TEST_F(CollabServiceTest, ASecondServiceOfTheSameInstanceIsRefused) {
  // A second cell (another DDS domain) configured like the first, on the same store: its service
  // has the same instance, exits 4 (a conflict) and names who holds it, so the two never overwrite each other's
  // position. Another instance runs beside the first. Killed, the first frees its instance at
  // once: a service started right after runs. (In one domain, the second process named
  // collaboration stops even before: ServiceRun.ASecondProcessUnderTheSameNameStopsBeforeItStartsWork.)
  ASSERT_NO_FATAL_FAILURE(start_service());
  auto twin = start_logged_service({"collaboration.database=" + database, "collaboration.instance_wait_s=0"});
  const auto status = output_and_status(*twin, 20s);
  ASSERT_TRUE(status) << twin->transcript();
  EXPECT_EQ(*status, 4) << "exit_code::kConflict\n" << twin->transcript();
  const std::string refused = "collaboration.instance: scope '" + std::string(kScope) + "' of task store " + database +
                              " is held by pid " + std::to_string(svc->pid()) + " on host ";
  EXPECT_NE(twin->transcript().find(refused), std::string::npos) << twin->transcript();
  EXPECT_NE(twin->transcript().find("stop that service, or give this one another collaboration.instance"),
            std::string::npos) << twin->transcript();
  expect_ok(command("status", {}), "the first service still answers");

  auto station2 = start_logged_service({"collaboration.database=" + database, "collaboration.instance=station-2"});
  std::optional<std::string> line;
  for (const auto until = std::chrono::steady_clock::now() + 20s; !line && std::chrono::steady_clock::now() < until;)
    if (auto l = station2->read_line(1s); l && l->find("(acting state as 'station-2')") != std::string::npos) line = l;
  EXPECT_TRUE(line) << "another instance starts beside the first\n" << station2->transcript();
  EXPECT_FALSE(station2->wait(0ms)) << station2->transcript();
  station2.reset();

  svc->kill(SIGKILL);
  ASSERT_TRUE(svc->wait(5s));
  ASSERT_NO_FATAL_FAILURE(start_service({"collaboration.instance_wait_s=0"}));
}

TEST_F(CollabServiceTest, AnInstanceTakenOverWhileItsConnectionWasBrokenStopsActing) {
  // PostgreSQL: the server ends the acting service's lock session (as a broken network would), and
  // a second service of the same instance (another cell's, configured alike) takes over and resumes the task. The first one finds the
  // instance taken at its next check: it stops acting, says so and exits 4 (a conflict).
  std::string why;
  auto pg = hc::testing::PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  database = pg->uri();
  // The first service checks its lock 15 s after it took it: long after the second one took over.
  ASSERT_NO_FATAL_FAILURE(start_service({"collaboration.instance_check_s=15"}));
  ASSERT_NO_FATAL_FAILURE(author_task("assembly"));
  expect_ok(command("act", {}), "act");

  auto admin = hc::store::open_postgres(pg->uri()).value();
  auto holders = admin->query("SELECT pid FROM pg_locks WHERE locktype = 'advisory' AND classid = 7283002 AND granted");
  ASSERT_TRUE(holders && holders->size() == 1u);
  ASSERT_TRUE(admin->query("SELECT pg_terminate_backend(?)", {(*holders)[0][0]}));
  auto twin = start_logged_service({"collaboration.database=" + database, "collaboration.instance_wait_s=2"});
  std::optional<std::string> resumed;
  for (const auto until = std::chrono::steady_clock::now() + 20s; !resumed && std::chrono::steady_clock::now() < until;)
    if (auto l = twin->read_line(1s); l && l->find("resumed task 'assembly'") != std::string::npos) resumed = l;
  ASSERT_TRUE(resumed) << "the second service takes over\n" << twin->transcript();

  ASSERT_TRUE(wait_for([&] { return has_state("acting stopped, this service stops: instance lost: the connection to "); },
                       25s)) << svc->transcript();
  const auto status = output_and_status(*svc, 10s);
  EXPECT_EQ(status, 4) << "exit_code::kConflict\n" << svc->transcript();
  EXPECT_FALSE(twin->wait(0ms)) << "the new holder goes on\n" << twin->transcript();
  const auto mode = peek_state("active_mode");
  EXPECT_TRUE(mode && *mode == "action") << "the first one wrote nothing more into the instance it lost";
}

TEST_F(CollabServiceTest, APostgresStoreResumesAfterSigkillAndOutlivesTheDatabaseServer) {
  // collaboration.database is a PostgreSQL URI (a private server on a Unix socket). The service
  // resumes from it after SIGKILL like from SQLite. A server restart goes unnoticed. A server that
  // hangs does not hold up frames, progress or robot commands; a server that is down is reported
  // (TaskState, Degraded), and the position reached meanwhile is stored once it is back.
  std::string why;
  auto pg = hc::testing::PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  database = pg->uri();
  ASSERT_NO_FATAL_FAILURE(start_service());
  std::size_t at = 0;
  ASSERT_NO_FATAL_FAILURE(act_until([&] { return fired_at("G2").has_value(); }, "G2 never fired", at));
  const auto& b = takes().act;
  auto last = command("status", {});
  ASSERT_TRUE(last);
  const auto expected = last->step_index;
  ASSERT_TRUE(arm_stored_at(expected));

  std::optional<cm::TaskState> resumed;
  ASSERT_NO_FATAL_FAILURE(kill_and_restart(resumed));
  EXPECT_EQ(resumed->step_index, expected);
  EXPECT_NE(resumed->message.find("arm at group " + std::to_string(expected)), std::string::npos) << resumed->message;

  ASSERT_TRUE(pg->restart(why)) << why;
  at = play(b, at, b.clip.size(), [&] { return fired_at("G3").has_value(); });
  ASSERT_LT(at, b.clip.size()) << "G3 never fired\n" << svc->transcript();
  ASSERT_TRUE(command("status", {}));
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_FALSE(has_state("task store unreachable")) << "a restart of the server is not an outage";
  }

  // Frozen: S1 is activated and followed to half way while nothing answers from the database.
  ASSERT_TRUE(pg->freeze(why)) << why;
  at = play(b, at, b.clip.size(), [&] { return s1_progress() >= 0.5f; });
  const bool followed = at < b.clip.size();
  ASSERT_TRUE(pg->thaw(why)) << why;
  ASSERT_TRUE(followed) << "S1 was not followed while the database hung\n" << svc->transcript();
  std::uint32_t s1 = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    s1 = *step_of("S1");
  }
  ASSERT_TRUE(arm_stored_at(s1, 0.3)) << "the position once the database answers again";

  // Down: S1 ends and the next group starts while the server is stopped.
  ASSERT_TRUE(pg->stop(why)) << why;
  play(b, at, b.clip.size());
  ASSERT_TRUE(wait_for([&] { return has_state("task store unreachable"); }, 10s)) << svc->transcript();
  last = command("status", {});
  ASSERT_TRUE(last);
  ASSERT_GT(last->step_index, s1) << "the take goes on past S1";
  ASSERT_TRUE(pg->start_server(why)) << why;
  ASSERT_TRUE(wait_for([&] { return has_state("task store reachable again"); }, 5s)) << svc->transcript();
  EXPECT_TRUE(arm_stored_at(last->step_index)) << "the group activated while the database was down is stored";

  // A command while the database hangs is answered; what it stores follows once it answers.
  ASSERT_TRUE(pg->freeze(why)) << why;
  const auto stopped = command("stop", {});
  ASSERT_TRUE(pg->thaw(why)) << why;
  ASSERT_TRUE(stopped) << "stop was not answered while the database hung\n" << svc->transcript();
  EXPECT_EQ(stopped->phase, cm::TaskPhase::TASK_ABORTED);
  EXPECT_TRUE(hrc::comm::wait_until([&] {
    auto mode = peek_state("active_mode");
    return mode && *mode == "authoring";
  }, 5s)) << "a restart would resume acting";
}

}  // namespace
