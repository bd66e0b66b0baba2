#pragma once
/// @file task_sequence.hpp
/// Groups over a Human Motion Clip and the per-robot HRC TaskSequence.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// Collaboration type of a group. Empty groups fill ungrouped stretches automatically and are
/// treated as Synchronize groups for progress monitoring.
enum class GroupType { Trigger, Synchronize, Empty };

const char* to_string(GroupType type);
Result<GroupType> parse_group_type(const std::string& s);

/// A contiguous stretch [begin, end) of frames of the clip.
struct Group {
  std::string name;
  GroupType type{GroupType::Trigger};
  std::size_t begin{0};
  std::size_t end{0};
  /// Trigger groups only: further performances of the gesture, recorded apart from the clip at
  /// the clip's rate (TaskSequence::add_example). Beyond the paper: each becomes one more template
  /// of the group's detector (one PCA over all of them), which on MSRC-12 raised held-out
  /// detection from 92.1 % with one authored repetition to 96.9 % with three.
  std::vector<std::vector<Vec9>> examples{};
  std::size_t size() const { return end - begin; }
};

/// Limits of Trigger examples: at most kMaxExamples per group, each lasting between
/// kExampleMinRatio and kExampleMaxRatio x the group (as a faster or slower performance).
inline constexpr std::size_t kMaxExamples = 10;
inline constexpr double kExampleMinRatio = 0.25;
inline constexpr double kExampleMaxRatio = 4.0;

/// A robot clip: joint vectors q[k] at times t[k] (seconds from the clip start).
struct RobotClip {
  std::string command;             ///< optional name of the action ("pick_red", ...)
  std::vector<double> t;           ///< strictly increasing, t[0] = 0
  std::vector<Eigen::VectorXd> q;  ///< same size as t, all the same dimension
  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
  /// Joint vector at progress p in [0, 1] (linear interpolation in time).
  Eigen::VectorXd sample(double progress) const;
};

Status validate(const RobotClip& clip);

/// The HRC TaskSequence of one robot: its groups over the shared clip and their robot actions.
/// Synchronize group -> robot trajectory of the same duration, sampled by progress.
/// Trigger group -> robot action that starts when the group completes.
class TaskSequence {
 public:
  TaskSequence() = default;
  explicit TaskSequence(std::string robot) : robot_(std::move(robot)) {}

  const std::string& robot() const { return robot_; }
  /// User-defined groups, sorted by begin.
  const std::vector<Group>& groups() const { return groups_; }
  const std::map<std::size_t, RobotClip>& actions() const { return actions_; }

  /// Adds a Trigger or Synchronize group; fails if empty, out of the clip or overlapping.
  Status add_group(Group g, std::size_t clip_size);
  /// Removes the user group that contains frame `frame`.
  Status ungroup(std::size_t frame);
  /// Assigns the robot clip of user group `index` (index into groups()).
  /// A Synchronize clip must last as long as the group (within one frame).
  Status assign_action(std::size_t index, RobotClip clip, double clip_rate_hz);
  /// Adds a further performance (frames at clip_rate_hz) of Trigger group `index` (index into
  /// groups()). Fails, changing nothing, for a Synchronize group, an index out of range, more than
  /// kMaxExamples, or a duration outside [kExampleMinRatio, kExampleMaxRatio] x the group's.
  Status add_example(std::size_t index, std::vector<Vec9> frames, double clip_rate_hz);
  /// Drops the examples of group `index`.
  Status clear_examples(std::size_t index);
  /// Drops example `example` (0-based) of group `index`, keeping the others in order.
  Status remove_example(std::size_t index, std::size_t example);
  /// Keeps only groups inside [begin, end) after a trim and shifts them; drops those cut.
  void on_trim(std::size_t begin, std::size_t end);

  /// Full sequence over a clip of clip_size frames: user groups plus Empty fillers, in order.
  std::vector<Group> full_sequence(std::size_t clip_size) const;
  /// Index into groups() of a full-sequence entry, or -1 for Empty fillers.
  long user_index(const Group& g) const;

 private:
  std::string robot_;
  std::vector<Group> groups_;
  std::map<std::size_t, RobotClip> actions_;  // key: index into groups_
};

}  // namespace hrc::collaboration
