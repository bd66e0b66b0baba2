#pragma once
/// @file collaboration_model.hpp
/// The GhostAR collaboration model in Action mode: push live frames, get robot events.
///
/// Each robot walks its own full TaskSequence (user groups + Empty fillers). The active group is
/// a Trigger (SPRING detector, fires once) or a Synchronize/Empty group (Algorithm 3 progress).
/// A group completes when its trigger fires or its progress reaches sync_complete; then the next
/// one is activated. While a Synchronize/Empty group is active, the following Trigger group is
/// already watched (look-ahead), so a user who finishes early or pauses long does not miss it.
/// A Trigger group with examples (Group::examples) gets one template per performance.

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/authored_task.hpp"
#include "core/performance_locator.hpp"
#include "core/progress_estimator.hpp"
#include "core/tracking_gap.hpp"
#include "core/trigger_detector.hpp"

namespace hrc::collaboration {

/// Model parameters.
struct ModelConfig {
  TriggerConfig trigger;
  ProgressConfig progress;
  double sync_complete{0.95};    ///< progress at which a Synchronize/Empty group completes, (0, 1]
  bool lookahead_trigger{true};  ///< watch the next Trigger group during Synchronize/Empty groups
  bool resample_stream{true};    ///< resample live frames to the clip rate
  /// Tracking loss (core/tracking_gap.hpp): gaps are bridged; longer than max_gap_s, reported. (0, 10] s.
  double max_gap_s{0.5};
  GapPolicy gap_policy{GapPolicy::Bridge};
  /// Bridge: a gap longer than this is not interpolated (the stream continues at the frame after
  /// it), so a user who left for minutes, or a clock that jumped forward, does not make thousands of
  /// made-up frames at once. [max_gap_s, 60] s.
  double max_bridge_s{5.0};
};

Status validate(const ModelConfig& cfg);

/// A group became active.
struct GroupActivated { std::string robot; std::size_t group{0}; std::string name; GroupType type{}; double time{0}; };
/// A Trigger group was detected as completed (the robot action starts now).
struct TriggerFired { std::string robot; std::size_t group{0}; std::string name; double time{0}; double distance{0}; };
/// Progress of the active Synchronize/Empty group.
struct SyncProgress { std::string robot; std::size_t group{0}; std::string name; GroupType type{}; double progress{0}; double time{0}; };
/// A command for the robot: start an authored action, or follow a joint set-point.
struct RobotCommand {
  enum class Kind { StartAction, Setpoint };
  std::string robot;
  std::size_t group{0};
  Kind kind{Kind::StartAction};
  std::string command;
  Eigen::VectorXd q;
  double time{0};
};
/// All groups of a robot's sequence are completed.
struct TaskCompleted { std::string robot; double time{0}; };
/// No tracked frame for more than max_gap_s (every robot): triggers wait, progress holds.
struct TrackingLost { double time{0}; double last_tracked{0}; };
/// Tracking is back after a gap longer than max_gap_s (bridged like a short one).
struct TrackingRestored { double time{0}; double gap_s{0}; };

/// The frames' clock went back by more than max_gap_s, for three frames in a row (the tracker
/// restarted): the stream starts again at `time`, and the armed trigger detectors start afresh.
/// Smaller steps back, and frames of a second clock interleaved with the first, are dropped.
struct StreamRestarted { double time{0}; double previous{0}; };

using Event = std::variant<GroupActivated, TriggerFired, SyncProgress, RobotCommand, TaskCompleted, TrackingLost,
                           TrackingRestored, StreamRestarted>;

/// Marks the events a publisher may drop: of the SyncProgress reports and Setpoint commands of one
/// robot's group in a batch, all but the latest. One frame can step many (a tracking gap is bridged
/// when tracking returns), and a robot needs only the newest set-point.
std::vector<bool> superseded_reports(const std::vector<Event>& events);

/// Teaching from a miss (CollaborationModel::teach_missed): the stretch of the recent stream
/// located as the missed performance of a robot's Trigger group (full-sequence index), at the
/// clip's rate, to be stored as one more example of the group (TaskSequence::add_example).
struct MissedPerformance {
  std::string robot;
  std::size_t group{0};
  std::vector<Vec9> frames;
  double cost{0.0};   ///< DTW distance per template sample (performance_locator.hpp)
  double score{0.0};  ///< cost / the group's threshold per sample (trigger_threshold(cfg, 1, spread))
  double ended_s_ago{0.0};  ///< its end, seconds of frame time before the command
  bool ended_in_search{true};  ///< within the search; else it ended earlier and the user stood still since
};

/// How near the recent motion is to the Trigger group a robot waits for (beyond the paper: the
/// paper's user learns nothing of a gesture that did not fire; this says how close it came).
struct TriggerScore {
  std::size_t group{0};  ///< full-sequence index of the awaited Trigger group
  std::string name;      ///< its name
  double score{0.0};     ///< min_k d_k / eps_k after the last frame: below `level`, ungated, held confirm_s, it fires
  double level{1.0};     ///< the acceptance level: 1, or raised by expected-time / relative acceptance
  bool ahead{false};     ///< watched ahead while the preceding Synchronize / Empty group runs
  /// score < level: the gate that rejected the match (end gate, duration), else None.
  TriggerDetector::Gate gate{TriggerDetector::Gate::None};
};

/// Online collaboration model for all robots of a task.
class CollaborationModel {
 public:
  /// Compiles the task (PCA per group, detectors). Starts each robot at task.current_group.
  static Result<CollaborationModel> create(const AuthoredTask& task, ModelConfig cfg);
  CollaborationModel(CollaborationModel&&) noexcept;
  CollaborationModel& operator=(CollaborationModel&&) noexcept;
  ~CollaborationModel();

  /// Feeds one live frame and appends the resulting events. A frame with non-finite coordinates
  /// is untracked (ModelConfig::gap_policy says what happens to it).
  void push(const MotionFrame& frame, std::vector<Event>& events);
  std::vector<Event> push(const MotionFrame& frame);

  /// Teaching from a miss (beyond the paper). The user says that the gesture of the Trigger group
  /// the robot is waiting for (the active one, or the next one while a Synchronize / Empty group
  /// runs) was just performed and not detected. The group fires now, with the same events as a
  /// detection (the user's word starts the robot's action). Returns the best match of the group's
  /// templates ending within the last `within_s` seconds of frames (nullopt if none is long enough
  /// and moves enough: locate_performance), for the caller to store as an example and then
  /// add_example(). Without its held ends it may have ended earlier (ended_s_ago > within_s: the
  /// user stood still after it). Errors (no event): within_s outside (0, kTeachMaxSearchSeconds], unknown
  /// robot, task completed, no Trigger group waited for.
  Result<std::optional<MissedPerformance>> teach_missed(const std::string& robot, std::vector<Event>& events,
                                                        double within_s = kTeachSearchSeconds);
  /// Adds a performance (at the clip's rate) to full-sequence Trigger group `group` of `robot`
  /// and recompiles its detector (one PCA over the group and its examples), as if authored.
  Status add_example(const std::string& robot, std::size_t group, std::vector<Vec9> frames);
  /// Replaces the examples of full-sequence group `group` of `robot` and recompiles its detector
  /// (re-armed) when it is a Trigger group; a Synchronize / Empty group has none to replace.
  Status set_examples(const std::string& robot, std::size_t group, std::vector<std::vector<Vec9>> examples);

  /// Per robot, where it is (persist it to resume): its full-sequence group index, and the progress
  /// of that group if it is a Synchronize / Empty one (else 0). Fills the vectors in place.
  void current_position(std::vector<std::size_t>& groups, std::vector<double>& progress) const;
  std::vector<std::size_t> current_groups() const;
  std::vector<double> current_progress() const;
  /// Jumps a robot to a group (resume after restart); resets detectors. progress: where a
  /// Synchronize / Empty group resumes, [0, 1] (ProgressEstimator::reset); ignored for a Trigger.
  Status set_current_group(const std::string& robot, std::size_t group, double progress = 0.0);
  /// The score of the Trigger group robot `robot` (an index) waits for, after the last frame;
  /// nullopt when it waits for none, or no frame has reached that group's detector since it was
  /// (re-)armed.
  std::optional<TriggerScore> trigger_score(std::size_t robot) const;
  /// Full sequence of a robot (user groups + Empty fillers).
  const std::vector<Group>& sequence(std::size_t robot) const;
  std::size_t robot_count() const;

 private:
  struct Impl;
  explicit CollaborationModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrc::collaboration
