#pragma once
/// @file collaboration_node.hpp
/// The collaboration service: a thin DDS adapter around hrc::collaboration's AuthoringSession,
/// CollaborationModel and TaskStore (see README "The service").
///
///   perception/motion_frame  -> record (HumanAuthoring) or push (Action)
///   collaboration/authoring  -> authoring operations (record, group, trim, assign, act, save, ...)
///   collaboration/trigger, collaboration/sync_progress, collaboration/task_state, robot/command <- events
///   collaboration/trigger_score <- how near the awaited gesture is (TriggerScoreSampler)
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/authoring_fsm.hpp"
#include "core/trigger_score_sampler.hpp"
#include "core/store/instance_lock.hpp"
#include "core/store/store_writer.hpp"
#include "core/task_store.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/collaboration.hpp"
#include "hrc_idl/perception.hpp"
#include "hrc_idl/robot.hpp"
#include "hrc_idl/system.hpp"

namespace hrc::collaboration {

/// Settings of the service (config/default.yaml, key `collaboration`).
struct NodeConfig {
  std::string database;  ///< SQLite file or PostgreSQL URI (postgresql://...); empty = default_task_store_location()
  std::string task;                       ///< task to load at start; empty = the one active at the last stop
  bool resume{true};                      ///< re-enter Action mode at the saved group if the task was acting
  std::vector<std::string> robots{"robot"};  ///< robot collaborators of a new recording (args override)
  double clip_rate_hz{kDefaultClipRateHz};   ///< rate the recording is resampled to, [10, 1000]
  /// A tracked point below this confidence makes its frame untracked (core/tracking_gap.hpp), [0, 1].
  double min_confidence{0.0};
  /// TriggerScore samples per second and robot while a Trigger group is awaited, [0, 100]; 0 = none.
  double score_rate_hz{10.0};
  /// Only MotionFrames whose header.source is this are used (one tracker per cell); "" = any.
  std::string source;
  /// Scope of the acting position and state in the store; "" = "<namespace>/<service name>".
  std::string instance;
  /// At start, how long to wait for another service holding the same instance to end, [0, 600] s.
  double instance_wait_s{15.0};
  /// PostgreSQL: how often the instance lock's session is checked (how soon a lost lock is seen), [0.1, 60] s.
  double instance_check_s{1.0};
  ModelConfig model;                      ///< trigger detection and progress parameters of the core
};

/// The ServiceNode "collaboration".
class CollaborationNode : public service::ServiceNode {
 public:
  CollaborationNode();

  CallbackReturn on_configure(config::Reader& cfg) override;
  CallbackReturn on_activate() override;
  void on_shutdown() override;
  /// Tracker watchdog: in Action mode, no MotionFrame for max(1 s, model.max_gap_s) is tracking lost.
  void on_tick() override;

 private:
  using Args = std::map<std::string, std::string>;
  using Handler = Status (CollaborationNode::*)(const hrc_collaboration::msg::AuthoringCommand&, const Args&);

  void on_frame(const hrc_perception::msg::MotionFrame& m);
  void on_command(const hrc_collaboration::msg::AuthoringCommand& cmd);
  Status dispatch(const std::string& verb, const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  void handle_events(const std::vector<Event>& events);
  Status resume_at_start();

  // authoring operations (each returns the core's Status; on error the session is unchanged)
  Status op_record(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_stop_recording(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_extend(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_group(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_ungroup(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_record_example(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_clear_examples(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_teach_missed(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_trim(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_assign(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_preview(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_act(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_stop(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_save(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_load(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);
  Status op_status(const hrc_collaboration::msg::AuthoringCommand& cmd, const Args& args);

  /// Starts Action mode on `task` at its current_group (a fresh start if it is empty).
  Status start_action(AuthoredTask task);
  void publish_state(const std::string& message);
  /// SyncProgress of one robot (its latched position): the group, the progress there, and whether
  /// it waits for the human's gesture (a Trigger group). Past its last group: step_count, 1.
  /// Stamped with the frame time it was computed from (`time`), else the wall clock.
  void publish_position(const std::string& robot, std::size_t group, double progress, std::optional<double> time);
  /// Every robot's position, from the task (after act or resume).
  void publish_positions();
  void publish_fault(const std::string& detail);
  /// Tracking lost / back ("Beyond the paper" 17): task phase paused / running, service degraded /
  /// recovered, TaskState message, log. No-op if already in that state.
  void set_tracking_lost(bool lost, const std::string& message);
  /// While acting, the position (each robot's group and progress), a taught example and the
  /// state go to the store from the writer's thread: a slow or unreachable database never holds
  /// up frames, triggers or robot commands.
  void post_position();
  /// A new recording is kept in the store (state `recording_draft`, through the writer) every
  /// kDraftPeriod while it grows and once more at stop_recording, until its task is saved or
  /// another is recorded or loaded; after a crash the service starts with it, in Observation.
  void post_draft(const MotionClip& frames);
  void clear_draft();
  /// Before a command writes or reads the store directly: the writer's earlier writes first
  /// (at most 2 s), so an older snapshot never lands after a newer one.
  Status settle_writer();
  /// On each tick: the writer failing (or recovering) makes the service Degraded (or not) and is
  /// said in TaskState; the writer keeps the latest position and retries until the store takes it.
  void watch_writer();
  /// On each tick: the instance lock lost to another service (PostgreSQL, after a broken
  /// connection) stops acting and the service (ServiceNode::fail): two must never act as one.
  void watch_instance_lock();
  /// Degraded while tracking is lost or the store fails; `why` is logged with the change.
  void refresh_degraded(const std::string& why);
  std::int32_t robot_id(const std::string& robot) const;
  /// After a frame in Action mode: each robot's TriggerScore sample, when one is due.
  void publish_trigger_scores(double t);

  NodeConfig cfg_;
  std::mutex mutex_;  // guards everything below: frames and commands arrive on vendor threads
  std::unique_ptr<store::InstanceLock> instance_lock_;  // this service alone acts in its scope
  std::optional<TaskStore> store_;                   // authoring commands (their errors go to the caller)
  std::unique_ptr<store::StoreWriter> writer_;       // writes while acting, from a thread of its own
  std::optional<AuthoringSession> session_;
  std::uint64_t command_seq_{0};
  std::uint64_t rejected_frames_{0};
  std::optional<comm::Publisher<hrc_collaboration::msg::TriggerFired>> trigger_pub_;
  std::optional<comm::Publisher<hrc_collaboration::msg::SyncProgress>> progress_pub_;
  std::optional<comm::Publisher<hrc_collaboration::msg::TriggerScore>> score_pub_;
  std::vector<TriggerScoreSampler> score_samplers_;  // per robot, while acting
  std::optional<comm::Publisher<hrc_collaboration::msg::TaskState>> state_pub_;
  std::optional<comm::Publisher<hrc_robot::msg::RobotCommand>> robot_pub_;
  std::optional<comm::Publisher<hrc_system::msg::ServiceEvent>> event_pub_;
  std::optional<comm::Subscriber<hrc_perception::msg::MotionFrame>> frame_sub_;
  std::optional<comm::Subscriber<hrc_collaboration::msg::AuthoringCommand>> command_sub_;
  hrc_collaboration::msg::TaskPhase phase_{hrc_collaboration::msg::TaskPhase::TASK_IDLE};
  std::string last_result_;
  std::string outcome_;  // what the command being handled did, for its answer (teach_missed, clear_examples)
  bool tracking_lost_{false};
  bool store_failing_{false};
  bool draft_posted_{false};                        // a recording_draft is in the store (or on its way)
  std::size_t drafted_frames_{0};
  std::chrono::steady_clock::time_point drafted_at_{};
  /// Per robot: the group and progress last written to the store (SyncProgress, throttled).
  std::map<std::string, std::pair<std::size_t, double>> saved_progress_;
  static constexpr double kProgressSaveStep = 0.05;
  std::chrono::steady_clock::time_point last_frame_wall_{};  // arrival of the last MotionFrame (or act)
};

}  // namespace hrc::collaboration
