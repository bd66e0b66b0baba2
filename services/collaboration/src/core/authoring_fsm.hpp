#pragma once
/// @file authoring_fsm.hpp
/// GhostAR authoring workflow: five modes and the operations allowed in each.
/// The transition table is plain data (kTransitions) so it can be tested row by row.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/authored_task.hpp"
#include "core/collaboration_model.hpp"

namespace hrc::collaboration {

/// Authoring modes of the paper.
enum class Mode { HumanAuthoring, RobotAuthoring, Observation, Preview, Action };

/// Operations of the workflow.
enum class Op {
  Record,             ///< append a live frame to the recording
  FinishRecording,    ///< end recording: the recording becomes (or extends) the clip
  Extend,             ///< start recording an extension from the clip's last pose
  Group,              ///< create a Trigger/Synchronize group
  Ungroup,            ///< remove a group
  Trim,               ///< keep a frame range of the clip
  SelectGroup,        ///< start authoring the robot action of a group
  AssignRobotAction,  ///< store the authored robot clip for the selected group
  CancelRobotAuthoring,
  Preview,      ///< simulate the whole task
  StopPreview,
  Act,          ///< start Action mode
  StopAction,
  RecordExample,  ///< start recording one more performance of a Trigger group (beyond the paper)
  ClearExamples,  ///< drop a Trigger group's examples
  TeachMissed,    ///< Action: the awaited gesture was missed; fire it and learn it (beyond the paper)
};

const char* to_string(Mode m);
const char* to_string(Op op);

/// One row of the transition table.
struct Transition {
  Mode from;
  Op op;
  Mode to;
};

/// The transition table. Operations not listed for a mode are not allowed in it.
std::span<const Transition> transitions();
/// Target mode of op in mode from, or nullopt if not allowed.
std::optional<Mode> next_mode(Mode from, Op op);

/// A robot pose and human pose of the Preview simulation at one time.
struct PreviewFrame {
  double t{0.0};
  Vec9 human{Vec9::Zero()};
  std::vector<std::optional<Eigen::VectorXd>> robot_q;  ///< per robot, if it moves at t
};

/// Result of AuthoringSession::teach_missed: the model's events (the group fired), whether the
/// located performance was stored as an example of the group, and a line saying what was done.
struct TeachOutcome {
  std::vector<Event> events;
  bool stored{false};
  std::string note;
};

/// An authoring session: holds the task and enforces the mode rules. Every operation returns a
/// Status with a clear error if it is invalid (wrong mode, empty clip, overlap, out of range).
class AuthoringSession {
 public:
  /// Starts in HumanAuthoring with the chosen robot collaborators.
  AuthoringSession(std::string task_name, std::vector<std::string> robots);
  /// Resumes editing a stored task (Observation mode).
  explicit AuthoringSession(AuthoredTask task);

  Mode mode() const { return mode_; }
  /// Human Authoring of a new clip (not extend, not an example): the frames recorded so far.
  /// nullptr otherwise. What the service keeps as a draft against a crash.
  const MotionClip* new_recording() const {
    return mode_ == Mode::HumanAuthoring && !extending_ && !example_for_ && task_.clip.empty() ? &recording_ : nullptr;
  }
  const AuthoredTask& task() const { return task_; }

  Status record(const MotionFrame& frame);
  Status finish_recording(double rate_hz = kDefaultClipRateHz);
  Status extend();
  /// Starts recording a further performance of user group `group_index` of `robot` (a Trigger
  /// group); finish_recording() resamples it to the clip rate and adds it as an example
  /// (TaskSequence::add_example). If that fails the recording is dropped, the task is unchanged
  /// and the session is back in Observation.
  Status record_example(const std::string& robot, std::size_t group_index);
  /// Drops the examples of user group `group_index` of `robot`, or only example `example`
  /// (1-based, as the teaching notes number them). Also while acting: the running model's detector
  /// of the group is rebuilt without them (re-armed), so a wrongly taught example is undone at once.
  Status clear_examples(const std::string& robot, std::size_t group_index,
                        std::optional<std::size_t> example = std::nullopt);
  Status group(const std::string& robot, Group g);
  Status ungroup(const std::string& robot, std::size_t frame);
  Status trim(std::size_t begin, std::size_t end);
  Status select_group(const std::string& robot, std::size_t group_index);
  Status assign_robot_action(RobotClip clip);
  Status cancel_robot_authoring();
  Status preview();
  /// Simulated frame at clip time t (Preview mode): the authored human pose and robot poses.
  Result<PreviewFrame> preview_at(double t) const;
  Status stop_preview();
  Status act(const ModelConfig& cfg = {});
  /// Action mode: feeds a live frame to the collaboration model.
  Result<std::vector<Event>> push(const MotionFrame& frame);
  /// Action mode: CollaborationModel::trigger_score of robot index `robot` (else nullopt).
  std::optional<TriggerScore> trigger_score(std::size_t robot) const;
  /// Action mode: teaching from a miss (CollaborationModel::teach_missed). The group fires; the
  /// located performance becomes an example of the group in the task (TaskSequence::add_example)
  /// and in the running model. If none is found, it already matches the group (score at most
  /// kTeachMinScore), or the group cannot take it (kMaxExamples, its duration), the task is
  /// unchanged and the outcome's note says why. `within_s`: how long ago the performance may have
  /// ended, (0, kTeachMaxSearchSeconds].
  Result<TeachOutcome> teach_missed(const std::string& robot, double within_s = kTeachSearchSeconds);
  Status stop_action();

 private:
  Status allow(Op op) const;
  void go(Op op);
  Status finish_example();

  AuthoredTask task_;
  Mode mode_{Mode::HumanAuthoring};
  MotionClip recording_;
  bool extending_{false};
  std::optional<std::pair<std::size_t, std::size_t>> example_for_;  // robot, group index
  std::optional<std::pair<std::size_t, std::size_t>> selected_;  // robot, group index
  std::optional<CollaborationModel> model_;
};

}  // namespace hrc::collaboration
