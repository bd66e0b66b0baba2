#include "collaboration_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "core/authoring_args.hpp"
#include "core/recording_draft.hpp"
#include "core/store/sql_connection.hpp"
#include "core/tracked_frame.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "model_config.hpp"

namespace hrc::collaboration {

namespace msg = hrc_collaboration::msg;
namespace qos = comm::qos;
using Cmd = msg::AuthoringCommand;

namespace {

constexpr const char* kMetaTask = "active_task";  // name of the task the service works on
constexpr const char* kMetaMode = "active_mode";  // "action" while acting, else "authoring"
constexpr const char* kMetaDraft = "recording_draft";  // a new recording until its task is saved ("" = none)
constexpr auto kDraftPeriod = std::chrono::seconds(2);

hrc_common::msg::Time to_time(double seconds) {
  const double s = std::floor(seconds);
  return {static_cast<std::int32_t>(s), static_cast<std::uint32_t>(std::min((seconds - s) * 1e9, 999999999.0))};
}

hrc_common::msg::Time now() {
  using namespace std::chrono;
  return to_time(duration<double>(system_clock::now().time_since_epoch()).count());
}

double to_seconds(const hrc_common::msg::Time& t) { return t.sec + t.nanosec * 1e-9; }

std::string bounded(std::string s, std::size_t n) {
  if (s.size() > n) s.resize(n);
  return s;
}

}  // namespace

CollaborationNode::CollaborationNode() : ServiceNode("collaboration") {
  cfg_.model.trigger.a = 0.8;  // generated-take defaults (README "Parameters and why")
  cfg_.model.trigger.confirm_s = 0.05;
}

service::CallbackReturn CollaborationNode::on_configure(config::Reader& cfg) {
  std::string db;
  cfg.read("collaboration.database", db);
  cfg_.database = db.empty() ? default_task_store_location() : db;
  cfg.read("collaboration.task", cfg_.task);
  cfg.read("collaboration.resume", cfg_.resume);
  cfg.read("collaboration.robots", cfg_.robots);
  if (cfg_.robots.empty()) cfg.fail("collaboration.robots", "must name at least one robot");
  cfg.read("collaboration.clip_rate_hz", cfg_.clip_rate_hz, 10.0, 1000.0);
  cfg.read("collaboration.min_confidence", cfg_.min_confidence, 0.0, 1.0);
  cfg.read("collaboration.score_rate_hz", cfg_.score_rate_hz, 0.0, 100.0);
  cfg.read("collaboration.source", cfg_.source);
  cfg.read("collaboration.instance", cfg_.instance);
  cfg.read("collaboration.instance_wait_s", cfg_.instance_wait_s, 0.0, 600.0);
  cfg.read("collaboration.instance_check_s", cfg_.instance_check_s, 0.1, 60.0);
  read_model_config(cfg, "collaboration.model", cfg_.model);
  set_tick_hz(2.0);
  return CallbackReturn::Success;
}

service::CallbackReturn CollaborationNode::on_activate() {
  if (const std::filesystem::path file(cfg_.database); !store::is_postgres_uri(cfg_.database) && file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
  }
  // Acting positions and state are this service's own in a store that others may share.
  const std::string scope = cfg_.instance.empty() ? participant().config().ns + "/" + name() : cfg_.instance;
  store::InstanceLock::Options lock_options;
  lock_options.wait_s = cfg_.instance_wait_s;
  lock_options.check_period_s = cfg_.instance_check_s;
  lock_options.on_wait = [&](const std::string& holder) {
    HRC_LOG_WARN(log(), "collaboration.instance '{}' is held by {}; waiting up to {:.0f} s for it to end", scope, holder,
                 cfg_.instance_wait_s);
  };
  auto held = store::InstanceLock::acquire(cfg_.database, scope, lock_options);
  if (!held) {
    if (held.error().code == ErrorCode::Conflict)  // exit 4: a launcher does not restart it while the other runs
      fail("collaboration.instance: " + held.error().message +
               "; stop that service, or give this one another collaboration.instance",
           Failure::Conflict);
    else
      report_error("collaboration.instance: " + held.error().message + " (collaboration.database)");
    return CallbackReturn::Failure;
  }
  instance_lock_ = std::move(*held);
  auto store = TaskStore::open(cfg_.database, scope);
  if (!store) {
    report_error(store.error().message + " (collaboration.database)");
    return CallbackReturn::Failure;
  }
  store_.emplace(std::move(*store));
  auto writer = store::StoreWriter::open(cfg_.database, scope);
  if (!writer) {
    report_error(writer.error().message + " (collaboration.database)");
    return CallbackReturn::Failure;
  }
  writer_ = std::move(*writer);
  HRC_LOG_INFO(log(), "task database {} (acting state as '{}')", store_->location(), scope);
  auto& p = participant();
  auto trig = p.create_publisher<msg::TriggerFired>("collaboration/trigger", qos::event());
  auto prog = p.create_publisher<msg::SyncProgress>("collaboration/sync_progress", qos::state_latched());
  auto score = p.create_publisher<msg::TriggerScore>("collaboration/trigger_score", qos::event());  // no dip lost
  auto state = p.create_publisher<msg::TaskState>("collaboration/task_state", qos::state_latched());
  auto robot = p.create_publisher<hrc_robot::msg::RobotCommand>("robot/command", qos::command());
  auto event = p.create_publisher<hrc_system::msg::ServiceEvent>("system/service_event", qos::event());
  if (!trig || !prog || !score || !state || !robot || !event) {
    report_error("cannot create the publishers");
    return CallbackReturn::Error;
  }
  trigger_pub_.emplace(std::move(*trig));
  progress_pub_.emplace(std::move(*prog));
  score_pub_.emplace(std::move(*score));
  state_pub_.emplace(std::move(*state));
  robot_pub_.emplace(std::move(*robot));
  event_pub_.emplace(std::move(*event));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto st = resume_at_start(); !st) report_error("start: " + st.error().message);
    publish_state(last_result_);
  }
  auto frames = p.create_subscriber<hrc_perception::msg::MotionFrame>(
      "perception/motion_frame", qos::sensor_stream(),
      [this](const hrc_perception::msg::MotionFrame& m, const comm::SampleInfo&) { on_frame(m); });
  auto cmds = p.create_subscriber<Cmd>("collaboration/authoring", qos::event(),
                                       [this](const Cmd& c, const comm::SampleInfo&) { on_command(c); });
  if (!frames || !cmds) {
    report_error("cannot create the subscribers");
    return CallbackReturn::Error;
  }
  frame_sub_.emplace(std::move(*frames));
  command_sub_.emplace(std::move(*cmds));
  return CallbackReturn::Success;
}

void CollaborationNode::on_shutdown() {
  std::lock_guard<std::mutex> lock(mutex_);
  frame_sub_.reset();
  command_sub_.reset();
  writer_.reset();  // the last position is written if the store answers within 2 s
}

Status CollaborationNode::resume_at_start() {
  // The service stopped while a new demonstration was recorded (or before its task was saved).
  if (auto d = store_->meta(kMetaDraft); d && !d->empty()) {
    auto draft = draft_from_json(*d);
    if (!draft) return make_error(draft.error().code, draft.error().message + " (kept in the store; record again to replace it)");
    session_.emplace(draft->task, draft->robots);
    for (const auto& f : draft->frames.frames)
      if (auto st = session_->record(f); !st) return st;
    if (auto st = session_->finish_recording(cfg_.clip_rate_hz); !st) return st;
    draft_posted_ = true;  // kept until the task is saved, or another is recorded or loaded
    last_result_ = fmt::format("recovered the recording of '{}' after a restart: {} frames, {:.1f} s; group it and save "
                               "it, or record again",
                               draft->task, draft->frames.size(), draft->frames.duration());
    HRC_LOG_WARN(log(), "{}", last_result_);
    return {};
  }
  std::string name = cfg_.task;
  if (name.empty())
    if (auto m = store_->meta(kMetaTask)) name = *m;
  if (name.empty()) {
    last_result_ = "no task loaded";
    return {};
  }
  auto task = store_->load(name);
  if (!task) return task.error();
  const auto mode = store_->meta(kMetaMode);
  const bool acting = mode && *mode == "action" && store_->meta(kMetaTask) && *store_->meta(kMetaTask) == name;
  if (!cfg_.resume || !acting) {
    session_.emplace(std::move(*task));
    last_result_ = "loaded task '" + name + "'";
    HRC_LOG_INFO(log(), "{} (Observation mode)", last_result_);
    return {};
  }
  const auto groups = task->current_group;
  const auto progress = task->current_progress;
  if (auto st = start_action(std::move(*task)); !st) return st;
  std::string where;
  for (std::size_t r = 0; r < groups.size(); ++r) {
    where += (r ? ", " : "") + session_->task().robots[r].robot() + " at group " + std::to_string(groups[r]);
    if (r < progress.size() && progress[r] > 0.0) where += fmt::format(" (progress {:.2f})", progress[r]);
  }
  last_result_ = "resumed task '" + name + "': " + where;
  HRC_LOG_INFO(log(), "{}", last_result_);
  return {};
}

void CollaborationNode::on_frame(const hrc_perception::msg::MotionFrame& m) {
  if (!cfg_.source.empty() && m.header.source != cfg_.source) {  // another tracker's frames
    count_dropped();
    return;
  }
  MotionFrame f;
  f.t = to_seconds(m.header.stamp);
  const auto point = [](const hrc_perception::msg::TrackedPoint& p) {
    return TrackedPosition{p.position.x, p.position.y, p.position.z, p.confidence};
  };
  f.v = frame_from_points({point(m.head), point(m.left_hand), point(m.right_hand)}, cfg_.min_confidence);
  const bool tracked = f.v.allFinite();
  count_in();  // every received frame, also while no task is loaded
  std::lock_guard<std::mutex> lock(mutex_);
  last_frame_wall_ = std::chrono::steady_clock::now();
  if (!session_) return;
  if (session_->mode() == Mode::HumanAuthoring) {
    if (auto st = session_->record(f); !st) {
      count_dropped();
      if (rejected_frames_++ % 100 == 0) HRC_LOG_WARN(log(), "frame {} not recorded: {}", m.frame_seq, st.error().message);
    }
  } else if (session_->mode() == Mode::Action) {
    auto ev = session_->push(f);
    if (ev) handle_events(*ev);
    if (ev) publish_trigger_scores(f.t);
    // Frames resumed after a silence that the watchdog reported, with no gap in the frames' own
    // clock (else the model reported TrackingRestored above).
    if (tracking_lost_ && tracked && ev)
      set_tracking_lost(false, "tracking restored: motion frames resumed");
  }
}

void CollaborationNode::on_tick() {
  std::lock_guard<std::mutex> lock(mutex_);
  watch_writer();
  watch_instance_lock();
  if (failed()) return;
  if (const MotionClip* rec = session_ ? session_->new_recording() : nullptr;
      rec && rec->size() >= 2 && rec->size() != drafted_frames_ && std::chrono::steady_clock::now() - drafted_at_ >= kDraftPeriod)
    post_draft(*rec);
  if (!session_ || session_->mode() != Mode::Action || tracking_lost_) return;
  const double silent_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_frame_wall_).count();
  if (silent_s > std::max(1.0, cfg_.model.max_gap_s))
    set_tracking_lost(true, fmt::format("tracking lost: no motion frames for {:.1f} s; triggers wait, progress holds", silent_s));
}

void CollaborationNode::set_tracking_lost(bool lost, const std::string& message) {
  if (lost == tracking_lost_) return;
  tracking_lost_ = lost;
  if (lost && phase_ == msg::TaskPhase::TASK_RUNNING) phase_ = msg::TaskPhase::TASK_PAUSED;
  if (!lost && phase_ == msg::TaskPhase::TASK_PAUSED) phase_ = msg::TaskPhase::TASK_RUNNING;
  refresh_degraded(message);  // logs the warning / the recovery
  publish_state(message);
}

void CollaborationNode::refresh_degraded(const std::string& why) { set_degraded(tracking_lost_ || store_failing_, why); }

void CollaborationNode::post_position() {
  const auto& task = session_->task();
  std::vector<RobotPosition> robots;
  for (std::size_t r = 0; r < task.robots.size() && r < task.current_group.size(); ++r)
    robots.push_back({task.robots[r].robot(), task.current_group[r],
                      r < task.current_progress.size() ? std::clamp(task.current_progress[r], 0.0, 1.0) : 0.0});
  writer_->post_position(task.name, std::move(robots));
}

void CollaborationNode::post_draft(const MotionClip& frames) {
  const auto& task = session_->task();
  RecordingDraft d{task.name, {}, frames};
  for (const auto& r : task.robots) d.robots.push_back(r.robot());
  writer_->post_state(kMetaDraft, draft_to_json(d));
  drafted_frames_ = frames.size();
  drafted_at_ = std::chrono::steady_clock::now();
  draft_posted_ = true;
}

void CollaborationNode::clear_draft() {
  if (!draft_posted_) return;
  writer_->post_state(kMetaDraft, "");
  draft_posted_ = false;
  drafted_frames_ = 0;
}

Status CollaborationNode::settle_writer() {
  if (writer_->flush(std::chrono::seconds(2))) return {};
  return make_error(ErrorCode::Io, "task store: earlier writes still wait for the database" +
                                       (writer_->failing() ? ": " + writer_->last_error() : std::string()));
}

void CollaborationNode::watch_writer() {
  if (!writer_ || writer_->failing() == store_failing_) return;
  store_failing_ = !store_failing_;
  if (store_failing_) report_error(writer_->last_error());
  const std::string m = store_failing_ ? "task store unreachable, acting goes on; the position is stored when it is back"
                                       : "task store reachable again: current position stored";
  refresh_degraded(m);
  publish_state(m);
}

void CollaborationNode::watch_instance_lock() {
  if (!instance_lock_ || failed()) return;
  const std::string why = instance_lock_->lost();
  if (why.empty()) return;
  writer_->abandon();  // the scope is the other service's now: write nothing more there
  const bool acting = session_ && session_->mode() == Mode::Action;
  if (acting && session_->stop_action()) phase_ = msg::TaskPhase::TASK_ABORTED;
  // What happens first: TaskState's message is bounded, the log has all of it.
  const std::string m = std::string(acting ? "acting stopped, " : "") + "this service stops: instance lost: " + why;
  publish_state(m);
  fail("collaboration.instance: " + m, Failure::Conflict);
}

void CollaborationNode::handle_events(const std::vector<Event>& events) {
  const auto& task = session_->task();
  const auto skip = superseded_reports(events);
  bool moved = false;  // a group change or a progress step: the position goes to the store
  for (std::size_t k = 0; k < events.size(); ++k) {
    if (skip[k]) continue;
    const auto& e = events[k];
    if (const auto* a = std::get_if<GroupActivated>(&e)) {
      moved = true;
      HRC_LOG_INFO(log(), "{}: group {} '{}' ({}) active at t={:.3f}", a->robot, a->group, a->name, to_string(a->type), a->time);
      publish_state("group " + std::to_string(a->group) + " '" + a->name + "' active (" + a->robot + ")");
      publish_position(a->robot, a->group, 0.0, a->time);
    } else if (const auto* tf = std::get_if<TriggerFired>(&e)) {
      msg::TriggerFired out;
      out.header = {to_time(tf->time), "", name()};
      out.trigger_id = bounded(tf->name, 64);
      out.task_id = bounded(task.name, 64);
      out.step_index = static_cast<std::uint32_t>(tf->group);
      out.detail = bounded("robot=" + tf->robot + " distance=" + std::to_string(tf->distance), 256);
      if (trigger_pub_->publish(out)) count_out();
    } else if (const auto* sp = std::get_if<SyncProgress>(&e)) {
      // Resume inside the group after a restart: the progress, every kProgressSaveStep.
      auto& saved = saved_progress_.try_emplace(sp->robot, std::numeric_limits<std::size_t>::max(), 0.0).first->second;
      if (saved.first != sp->group || sp->progress >= saved.second + kProgressSaveStep) {
        moved = true;
        saved = {sp->group, sp->progress};
      }
      publish_position(sp->robot, sp->group, sp->progress, sp->time);
    } else if (const auto* rc = std::get_if<RobotCommand>(&e)) {
      hrc_robot::msg::RobotCommand out;
      out.header = {to_time(rc->time), bounded(rc->command, 64), name()};
      out.robot_id = robot_id(rc->robot);
      out.command_id = ++command_seq_;
      out.kind = rc->kind == RobotCommand::Kind::Setpoint ? hrc_robot::msg::RobotCommandKind::ROBOT_CMD_MOVE_JOINTS
                                                           : hrc_robot::msg::RobotCommandKind::ROBOT_CMD_FOLLOW_TRAJECTORY;
      out.joint_goal.assign(rc->q.data(), rc->q.data() + std::min<Eigen::Index>(rc->q.size(), 16));
      out.speed_scaling = 1.0;
      if (robot_pub_->publish(out)) count_out();
    } else if (const auto* lost = std::get_if<TrackingLost>(&e)) {
      set_tracking_lost(true, fmt::format("tracking lost: no tracked frame since t={:.3f}; triggers wait, progress holds",
                                          lost->last_tracked));
    } else if (const auto* rs = std::get_if<StreamRestarted>(&e)) {
      const std::string m = fmt::format("tracker clock went back from t={:.3f} to t={:.3f}: stream restarted, triggers re-armed",
                                        rs->previous, rs->time);
      HRC_LOG_WARN(log(), "{}", m);
      publish_state(m);
    } else if (const auto* back = std::get_if<TrackingRestored>(&e)) {
      set_tracking_lost(false, fmt::format("tracking restored at t={:.3f} after {:.2f} s", back->time, back->gap_s));
    } else if (const auto* done = std::get_if<TaskCompleted>(&e)) {
      moved = true;  // the robot's group is now past its last one
      const auto& cg = task.current_group;
      bool all = true;
      for (std::size_t r = 0; r < cg.size(); ++r)
        all = all && cg[r] >= task.robots[r].full_sequence(task.clip.size()).size();
      if (all) phase_ = msg::TaskPhase::TASK_SUCCEEDED;
      publish_state("robot " + done->robot + " completed the task");
      publish_position(done->robot, std::numeric_limits<std::size_t>::max(), 1.0, done->time);
    }
  }
  if (moved) post_position();
}

void CollaborationNode::publish_position(const std::string& robot, std::size_t group, double progress,
                                         std::optional<double> time) {
  const auto& task = session_->task();
  const auto ri = find_robot(task, robot);
  if (!ri) return;
  const auto full = task.robots[*ri].full_sequence(task.clip.size());
  const bool done = group >= full.size();
  msg::SyncProgress out;
  out.robot_id = static_cast<std::int32_t>(*ri);
  out.header = {time ? to_time(*time) : now(), "", name()};
  out.task_id = bounded(task.name, 64);
  out.step_index = static_cast<std::uint32_t>(done ? full.size() : group);
  out.step_count = static_cast<std::uint32_t>(full.size());
  out.progress = static_cast<float>(done ? 1.0 : progress);
  out.waiting_for_human = !done && full[group].type == GroupType::Trigger;
  if (progress_pub_->publish(out)) count_out();
}

void CollaborationNode::publish_positions() {
  const auto& task = session_->task();
  for (std::size_t r = 0; r < task.robots.size(); ++r)
    publish_position(task.robots[r].robot(), r < task.current_group.size() ? task.current_group[r] : 0,
                     r < task.current_progress.size() ? task.current_progress[r] : 0.0, std::nullopt);
}

std::int32_t CollaborationNode::robot_id(const std::string& robot) const {
  const auto ri = find_robot(session_->task(), robot);
  return ri ? static_cast<std::int32_t>(*ri) : -1;
}

void CollaborationNode::on_command(const Cmd& cmd) {
  Args args;
  for (const auto& kv : cmd.args) args[kv.key] = kv.value;
  static const std::map<msg::AuthoringOp, std::string> kDefaultVerb{
      {msg::AuthoringOp::AUTHORING_BEGIN, "record"},  {msg::AuthoringOp::AUTHORING_ADD_STEP, "group"},
      {msg::AuthoringOp::AUTHORING_REMOVE_STEP, "ungroup"}, {msg::AuthoringOp::AUTHORING_COMMIT, "save"},
      {msg::AuthoringOp::AUTHORING_ABORT, "stop"}};
  std::string verb;
  if (auto it = args.find("action"); it != args.end()) verb = it->second;
  else if (auto d = kDefaultVerb.find(cmd.op); d != kDefaultVerb.end()) verb = d->second;
  std::lock_guard<std::mutex> lock(mutex_);
  if (failed()) return;  // stopping: another service took this one's instance
  count_in();
  outcome_.clear();
  const Status st = dispatch(verb, cmd, args);
  const std::string head = "command " + std::to_string(cmd.command_id) + " " + (verb.empty() ? "?" : verb);
  if (st) {
    HRC_LOG_INFO(log(), "{}: ok", head);
    // A status answer also says how the service started (resumed, recovered, ...): TaskState is
    // latched state, so a client that connects after the start would not see that message.
    // teach_missed and clear_examples say what they did in the answer: hrc collab cmd prints it.
    publish_state(head + ": ok" + (outcome_.empty() ? "" : "; " + outcome_) +
                  (verb == "status" && !last_result_.empty() ? "; at start: " + last_result_ : ""));
  } else {
    const std::string detail = head + ": " + to_string(st.error().code) + ": " + st.error().message;
    report_error(detail);
    publish_fault(detail);
    publish_state(detail);
  }
}

Status CollaborationNode::dispatch(const std::string& verb, const Cmd& cmd, const Args& args) {
  static const std::map<std::string, Handler> kHandlers{
      {"record", &CollaborationNode::op_record},   {"stop_recording", &CollaborationNode::op_stop_recording},
      {"extend", &CollaborationNode::op_extend},   {"group", &CollaborationNode::op_group},
      {"ungroup", &CollaborationNode::op_ungroup}, {"trim", &CollaborationNode::op_trim},
      {"assign", &CollaborationNode::op_assign},   {"preview", &CollaborationNode::op_preview},
      {"act", &CollaborationNode::op_act},         {"stop", &CollaborationNode::op_stop},
      {"save", &CollaborationNode::op_save},       {"load", &CollaborationNode::op_load},
      {"status", &CollaborationNode::op_status},
      {"record_example", &CollaborationNode::op_record_example},
      {"clear_examples", &CollaborationNode::op_clear_examples},
      {"teach_missed", &CollaborationNode::op_teach_missed}};
  const auto it = kHandlers.find(verb);
  if (it == kHandlers.end())
    return make_error(ErrorCode::InvalidArgument, "unknown action '" + verb + "' (record, stop_recording, extend, group, "
                                                  "ungroup, record_example, clear_examples, trim, assign, preview, act, "
                                                  "teach_missed, stop, save, load, status)");
  if (verb != "record" && verb != "load" && verb != "status" && !session_)
    return make_error(ErrorCode::NotAllowed, "no task: record or load one first");
  return (this->*(it->second))(cmd, args);
}

Status CollaborationNode::op_record(const Cmd& cmd, const Args& args) {
  if (cmd.task_id.empty()) return make_error(ErrorCode::InvalidArgument, "record: task_id is empty");
  if (session_ && session_->mode() == Mode::Action) return make_error(ErrorCode::NotAllowed, "record: stop acting first");
  auto robots = parse_robots(args, cfg_.robots);
  if (!robots) return robots.error();
  clear_draft();  // an earlier recording's, replaced by this one
  session_.emplace(cmd.task_id, *robots);
  phase_ = msg::TaskPhase::TASK_IDLE;
  return {};
}

Status CollaborationNode::op_stop_recording(const Cmd&, const Args&) {
  const bool fresh = session_->new_recording() != nullptr;
  if (auto st = session_->finish_recording(cfg_.clip_rate_hz); !st) return st;
  if (fresh) post_draft(session_->task().clip);  // the whole recording, until the task is saved
  return {};
}

Status CollaborationNode::op_extend(const Cmd&, const Args&) { return session_->extend(); }

Status CollaborationNode::op_status(const Cmd&, const Args&) { return {}; }  // answered by the TaskState

Status CollaborationNode::op_group(const Cmd&, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  auto group = parse_group(session_->task().clip, args);
  if (!group) return group.error();
  return session_->group(session_->task().robots[*ri].robot(), std::move(*group));
}

Status CollaborationNode::op_ungroup(const Cmd& cmd, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  const auto& ts = session_->task().robots[*ri];
  if (cmd.step_index >= ts.groups().size())
    return make_error(ErrorCode::OutOfRange, "ungroup: group " + std::to_string(cmd.step_index) + " >= " +
                                                 std::to_string(ts.groups().size()) + " groups of '" + ts.robot() + "'");
  return session_->ungroup(ts.robot(), ts.groups()[cmd.step_index].begin);
}

Status CollaborationNode::op_record_example(const Cmd& cmd, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  return session_->record_example(session_->task().robots[*ri].robot(), cmd.step_index);
}

// Observation, or while acting (undoing a wrongly taught example): all examples of the group, or
// only example=K (1-based, as teach_missed's note numbers them).
Status CollaborationNode::op_clear_examples(const Cmd& cmd, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  std::optional<std::size_t> example;
  if (args.count("example")) {
    auto k = arg_index(args, "example");
    if (!k) return k.error();
    example = *k;
  }
  const auto& robot = session_->task().robots[*ri].robot();
  if (auto st = session_->clear_examples(robot, cmd.step_index, example); !st) return st;
  const auto& g = session_->task().robots[*ri].groups()[cmd.step_index];
  outcome_ = (example ? "dropped example " + std::to_string(*example) : std::string("dropped the examples")) + " of group '" +
             g.name + "' (" + std::to_string(g.examples.size()) + " left)";
  if (session_->mode() == Mode::Action) writer_->post_task(session_->task());  // as teach_missed does
  return {};
}

// Action mode: the awaited Trigger gesture was performed and missed. The group fires now; the
// performance located in the recent frames is stored with the task as one more example.
Status CollaborationNode::op_teach_missed(const Cmd&, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  auto within = parse_teach_window(args);
  if (!within) return within.error();
  auto out = session_->teach_missed(session_->task().robots[*ri].robot(), *within);
  if (!out) return out.error();
  handle_events(out->events);
  HRC_LOG_INFO(log(), "teach_missed ({}): {}", session_->task().robots[*ri].robot(), out->note);
  outcome_ = out->note;
  if (out->stored) writer_->post_task(session_->task());  // acting: the robot does not wait for the store
  return {};
}

Status CollaborationNode::op_trim(const Cmd&, const Args& args) {
  auto range = parse_frame_range(session_->task().clip, args);
  if (!range) return range.error();
  return session_->trim(range->first, range->second);
}

Status CollaborationNode::op_assign(const Cmd& cmd, const Args& args) {
  auto ri = parse_robot_index(session_->task(), args);
  if (!ri) return ri.error();
  const auto& task = session_->task();
  const auto& ts = task.robots[*ri];
  if (auto st = session_->select_group(ts.robot(), cmd.step_index); !st) return st;
  auto duration = parse_action_duration(ts.groups()[cmd.step_index], task.clip.rate_hz, args);
  auto clip = duration ? parse_robot_clip(args, *duration) : Result<RobotClip>(duration.error());
  const Status st = clip ? session_->assign_robot_action(std::move(*clip)) : Status(clip.error());
  if (!st) (void)session_->cancel_robot_authoring();  // back to Observation, nothing assigned
  return st;
}

Status CollaborationNode::op_preview(const Cmd&, const Args& args) {
  if (session_->mode() != Mode::Preview)
    if (auto st = session_->preview(); !st) return st;
  if (!args.count("t")) return {};
  auto t = arg_number(args, "t");
  if (!t) return t.error();
  auto pf = session_->preview_at(*t);
  if (!pf) return pf.error();
  for (std::size_t r = 0; r < pf->robot_q.size(); ++r) {
    if (!pf->robot_q[r]) continue;
    hrc_robot::msg::RobotCommand out;
    out.header = {to_time(*t), "preview", name()};
    out.robot_id = static_cast<std::int32_t>(r);
    out.command_id = ++command_seq_;
    out.kind = hrc_robot::msg::RobotCommandKind::ROBOT_CMD_MOVE_JOINTS;
    const auto& q = *pf->robot_q[r];
    out.joint_goal.assign(q.data(), q.data() + std::min<Eigen::Index>(q.size(), 16));
    if (robot_pub_->publish(out)) count_out();
  }
  return {};
}

void CollaborationNode::publish_trigger_scores(double t) {
  for (std::size_t r = 0; r < score_samplers_.size(); ++r) {
    const auto due = score_samplers_[r].add(t, session_->trigger_score(r));
    if (!due) continue;
    msg::TriggerScore out;
    out.robot_id = static_cast<std::int32_t>(r);
    out.header = {to_time(t), "", name()};
    out.task_id = bounded(session_->task().name, 64);
    out.step_index = static_cast<std::uint32_t>(due->group);
    out.trigger_id = bounded(due->name, 64);
    out.score = static_cast<float>(std::min(due->score, 100.0));
    out.level = static_cast<float>(due->level);
    out.ahead = due->ahead;
    using Gate = TriggerDetector::Gate;
    out.gate = due->gate == Gate::Tail       ? msg::TriggerGate::TRIGGER_GATE_END
               : due->gate == Gate::TooShort ? msg::TriggerGate::TRIGGER_GATE_TOO_SHORT
               : due->gate == Gate::TooLong  ? msg::TriggerGate::TRIGGER_GATE_TOO_LONG
               : due->gate == Gate::OffPlane ? msg::TriggerGate::TRIGGER_GATE_OFF_PLANE
               : due->gate == Gate::Spatial  ? msg::TriggerGate::TRIGGER_GATE_SPATIAL
                                             : msg::TriggerGate::TRIGGER_GATE_NONE;
    if (score_pub_->publish(out)) count_out();
  }
}

Status CollaborationNode::start_action(AuthoredTask task) {
  AuthoringSession s(std::move(task));
  if (auto st = s.act(cfg_.model); !st) return st;
  // A position of an earlier run still waiting or being written must not land after this one.
  writer_->discard_position();
  if (auto st = settle_writer(); !st) return st;
  for (std::size_t r = 0; r < s.task().robots.size(); ++r) {
    const std::size_t g = r < s.task().current_group.size() ? s.task().current_group[r] : 0;
    if (auto st = store_->save_progress(s.task().name, s.task().robots[r].robot(), g); !st) return st;
  }
  if (auto st = store_->set_meta(kMetaTask, s.task().name); !st) return st;
  if (auto st = store_->set_meta(kMetaMode, "action"); !st) return st;
  session_.emplace(std::move(s));
  score_samplers_.assign(cfg_.score_rate_hz > 0.0 ? session_->task().robots.size() : 0,
                         TriggerScoreSampler(std::max(cfg_.score_rate_hz, 1e-3)));
  phase_ = msg::TaskPhase::TASK_RUNNING;
  tracking_lost_ = false;
  saved_progress_.clear();
  refresh_degraded("acting");
  last_frame_wall_ = std::chrono::steady_clock::now();  // the watchdog counts from here
  publish_positions();
  return {};
}

Status CollaborationNode::op_act(const Cmd&, const Args&) {
  if (session_->mode() != Mode::Observation)
    return make_error(ErrorCode::NotAllowed, std::string("operation Act is not allowed in ") + to_string(session_->mode()) + " mode");
  AuthoredTask task = session_->task();
  task.current_group.clear();  // a fresh run starts at the first group
  task.current_progress.clear();
  if (auto st = store_->save(task); !st) return st;
  clear_draft();
  return start_action(std::move(task));
}

Status CollaborationNode::op_stop(const Cmd&, const Args&) {
  switch (session_->mode()) {
    case Mode::Action:
      if (auto st = session_->stop_action(); !st) return st;
      phase_ = msg::TaskPhase::TASK_ABORTED;
      tracking_lost_ = false;
      refresh_degraded("stopped");
      writer_->post_state(kMetaMode, "authoring");  // the last of this run's writes, like its positions
      return {};
    case Mode::Preview: return session_->stop_preview();
    case Mode::RobotAuthoring: return session_->cancel_robot_authoring();
    case Mode::HumanAuthoring: return session_->finish_recording(cfg_.clip_rate_hz);
    case Mode::Observation: break;
  }
  return make_error(ErrorCode::NotAllowed, "stop: nothing to stop in Observation mode");
}

Status CollaborationNode::op_save(const Cmd& cmd, const Args&) {
  const auto& task = session_->task();
  if (!cmd.task_id.empty() && cmd.task_id != task.name)
    return make_error(ErrorCode::InvalidArgument, "save: task_id '" + cmd.task_id + "' is not the open task '" + task.name + "'");
  if (task.clip.empty()) return make_error(ErrorCode::EmptyClip, "save: the clip is empty");
  if (session_->mode() == Mode::Action) {  // acting: the robot does not wait for the store
    writer_->post_task(task);
    writer_->post_state(kMetaTask, task.name);
    return {};
  }
  if (auto st = settle_writer(); !st) return st;
  if (auto st = store_->save(task); !st) return st;
  clear_draft();  // the recording is in the saved task now
  return store_->set_meta(kMetaTask, task.name);
}

Status CollaborationNode::op_load(const Cmd& cmd, const Args&) {
  if (session_ && session_->mode() == Mode::Action) return make_error(ErrorCode::NotAllowed, "load: stop acting first");
  if (auto st = settle_writer(); !st) return st;
  auto task = store_->load(cmd.task_id);
  if (task) clear_draft();  // the session that had it is replaced
  if (!task) return task.error();
  session_.emplace(std::move(*task));
  phase_ = msg::TaskPhase::TASK_IDLE;
  if (auto st = store_->set_meta(kMetaTask, cmd.task_id); !st) return st;
  return store_->set_meta(kMetaMode, "authoring");
}

void CollaborationNode::publish_state(const std::string& message) {
  msg::TaskState s;
  s.header = {now(), "", name()};
  s.phase = phase_;
  std::string mode = "Idle";
  if (session_) {
    const auto& task = session_->task();
    mode = to_string(session_->mode());
    s.task_id = bounded(task.name, 64);
    if (!task.robots.empty()) {
      const auto full = task.robots[0].full_sequence(task.clip.size());
      const std::size_t g = task.current_group.empty() ? 0 : task.current_group[0];
      s.step_index = static_cast<std::uint32_t>(g);
      s.step_count = static_cast<std::uint32_t>(full.size());
      if (session_->mode() == Mode::Action && g < full.size()) s.active_step = bounded(full[g].name, 64);
    }
  }
  s.message = bounded("mode=" + mode + "; " + message, 256);
  if (state_pub_ && state_pub_->publish(s)) count_out();
}

void CollaborationNode::publish_fault(const std::string& detail) {
  hrc_system::msg::ServiceEvent e;
  e.header = {now(), "", name()};
  const auto id = service::service_id(name());
  std::copy(id.begin(), id.end(), e.service_id.begin());
  e.name = bounded(name(), 64);
  e.kind = hrc_system::msg::ServiceEventKind::SERVICE_EVENT_FAULT;
  e.from_state = e.to_state = hrc_system::msg::ServiceState::SERVICE_ACTIVE;
  e.detail = bounded(detail, 256);
  if (event_pub_ && event_pub_->publish(e)) count_out();
}

}  // namespace hrc::collaboration
