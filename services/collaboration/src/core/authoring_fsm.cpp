#include "core/authoring_fsm.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/performance_locator.hpp"

namespace hrc::collaboration {

namespace {

using M = Mode;
constexpr std::array kTable{
    Transition{M::HumanAuthoring, Op::Record, M::HumanAuthoring},
    Transition{M::HumanAuthoring, Op::FinishRecording, M::Observation},
    Transition{M::Observation, Op::Extend, M::HumanAuthoring},
    Transition{M::Observation, Op::Group, M::Observation},
    Transition{M::Observation, Op::Ungroup, M::Observation},
    Transition{M::Observation, Op::Trim, M::Observation},
    Transition{M::Observation, Op::SelectGroup, M::RobotAuthoring},
    Transition{M::RobotAuthoring, Op::AssignRobotAction, M::Observation},
    Transition{M::RobotAuthoring, Op::CancelRobotAuthoring, M::Observation},
    Transition{M::Observation, Op::Preview, M::Preview},
    Transition{M::Preview, Op::StopPreview, M::Observation},
    Transition{M::Observation, Op::Act, M::Action},
    Transition{M::Action, Op::StopAction, M::Observation},
    Transition{M::Observation, Op::RecordExample, M::HumanAuthoring},
    Transition{M::Observation, Op::ClearExamples, M::Observation},
    Transition{M::Action, Op::ClearExamples, M::Action},
    Transition{M::Action, Op::TeachMissed, M::Action},
};

}  // namespace

const char* to_string(Mode m) {
  switch (m) {
    case Mode::HumanAuthoring: return "HumanAuthoring";
    case Mode::RobotAuthoring: return "RobotAuthoring";
    case Mode::Observation: return "Observation";
    case Mode::Preview: return "Preview";
    case Mode::Action: return "Action";
  }
  return "?";
}

const char* to_string(Op op) {
  constexpr const char* names[] = {"Record", "FinishRecording", "Extend", "Group", "Ungroup", "Trim",
                                   "SelectGroup", "AssignRobotAction", "CancelRobotAuthoring",
                                   "Preview", "StopPreview", "Act", "StopAction", "RecordExample",
                                   "ClearExamples", "TeachMissed"};
  return names[static_cast<int>(op)];
}

std::span<const Transition> transitions() { return kTable; }

std::optional<Mode> next_mode(Mode from, Op op) {
  for (const auto& t : kTable)
    if (t.from == from && t.op == op) return t.to;
  return std::nullopt;
}

AuthoringSession::AuthoringSession(std::string task_name, std::vector<std::string> robots) {
  task_.name = std::move(task_name);
  for (auto& r : robots) task_.robots.emplace_back(std::move(r));
}

AuthoringSession::AuthoringSession(AuthoredTask task) : task_(std::move(task)), mode_(Mode::Observation) {}

Status AuthoringSession::allow(Op op) const {
  if (next_mode(mode_, op)) return {};
  return make_error(ErrorCode::NotAllowed,
                    std::string("operation ") + to_string(op) + " is not allowed in " + to_string(mode_) + " mode");
}

void AuthoringSession::go(Op op) { mode_ = *next_mode(mode_, op); }

Status AuthoringSession::record(const MotionFrame& frame) {
  if (auto st = allow(Op::Record); !st) return st;
  if (!recording_.empty() && !(frame.t > recording_.frames.back().t))
    return make_error(ErrorCode::InvalidArgument, "record: timestamps must increase");
  recording_.frames.push_back(frame);
  return {};
}

Status AuthoringSession::finish_recording(double rate_hz) {
  if (auto st = allow(Op::FinishRecording); !st) return st;
  if (example_for_) return finish_example();
  if (recording_.size() < 2) return make_error(ErrorCode::EmptyClip, "finish_recording: nothing recorded (need >= 2 frames)");
  auto clip = extending_ ? collaboration::extend(task_.clip, recording_) : resample(recording_, rate_hz);
  if (!clip) return clip.error();
  task_.clip = std::move(*clip);
  recording_ = {};
  extending_ = false;
  go(Op::FinishRecording);
  return {};
}

Status AuthoringSession::finish_example() {
  const auto [ri, gi] = *example_for_;
  example_for_.reset();
  auto rec = recording_.size() >= 2 ? resample(recording_, task_.clip.rate_hz)
                                    : Result<MotionClip>(make_error(ErrorCode::EmptyClip, "example: nothing recorded (need >= 2 frames)"));
  recording_ = {};
  go(Op::FinishRecording);  // back to Observation whatever happens to the example
  if (!rec) return make_error(rec.error().code, rec.error().message + "; the recording was dropped");
  std::vector<Vec9> frames;
  frames.reserve(rec->size());
  for (const auto& f : rec->frames) frames.push_back(f.v);
  auto st = task_.robots[ri].add_example(gi, std::move(frames), task_.clip.rate_hz);
  if (!st) return make_error(st.error().code, st.error().message + "; the recording was dropped");
  return {};
}

Status AuthoringSession::record_example(const std::string& robot, std::size_t group_index) {
  if (auto st = allow(Op::RecordExample); !st) return st;
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  const auto& groups = task_.robots[*ri].groups();
  if (group_index >= groups.size())
    return make_error(ErrorCode::OutOfRange, "record_example: group " + std::to_string(group_index) + " >= " +
                                                 std::to_string(groups.size()) + " groups");
  if (groups[group_index].type != GroupType::Trigger)
    return make_error(ErrorCode::InvalidArgument, "record_example: group '" + groups[group_index].name +
                                                      "' is not a trigger group");
  if (groups[group_index].examples.size() >= kMaxExamples)
    return make_error(ErrorCode::OutOfRange, "record_example: group '" + groups[group_index].name + "' already has " +
                                                 std::to_string(kMaxExamples) + " examples (the most allowed)");
  example_for_ = {*ri, group_index};
  go(Op::RecordExample);
  return {};
}

Status AuthoringSession::clear_examples(const std::string& robot, std::size_t group_index,
                                        std::optional<std::size_t> example) {
  if (auto st = allow(Op::ClearExamples); !st) return st;
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  auto& ts = task_.robots[*ri];
  if (example && *example == 0) return make_error(ErrorCode::OutOfRange, "clear_examples: examples are numbered from 1");
  const Status st = example ? ts.remove_example(group_index, *example - 1) : ts.clear_examples(group_index);
  if (!st || mode_ != Mode::Action) return st;
  const auto& seq = model_->sequence(*ri);  // the group's full-sequence index in the running model
  for (std::size_t i = 0; i < seq.size(); ++i)
    if (ts.user_index(seq[i]) == static_cast<long>(group_index))
      return model_->set_examples(robot, i, ts.groups()[group_index].examples);
  return {};  // not a group of the running model (cannot happen: the task is not edited while acting)
}

Status AuthoringSession::extend() {
  if (auto st = allow(Op::Extend); !st) return st;
  if (task_.clip.empty()) return make_error(ErrorCode::EmptyClip, "extend: the clip is empty");
  extending_ = true;
  go(Op::Extend);
  return {};
}

Status AuthoringSession::group(const std::string& robot, Group g) {
  if (auto st = allow(Op::Group); !st) return st;
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  return task_.robots[*ri].add_group(std::move(g), task_.clip.size());
}

Status AuthoringSession::ungroup(const std::string& robot, std::size_t frame) {
  if (auto st = allow(Op::Ungroup); !st) return st;
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  return task_.robots[*ri].ungroup(frame);
}

Status AuthoringSession::trim(std::size_t begin, std::size_t end) {
  if (auto st = allow(Op::Trim); !st) return st;
  auto clip = collaboration::trim(task_.clip, begin, end);
  if (!clip) return clip.error();
  task_.clip = std::move(*clip);
  for (auto& ts : task_.robots) ts.on_trim(begin, end);
  task_.current_group.clear();
  task_.current_progress.clear();
  return {};
}

Status AuthoringSession::select_group(const std::string& robot, std::size_t group_index) {
  if (auto st = allow(Op::SelectGroup); !st) return st;
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  if (group_index >= task_.robots[*ri].groups().size())
    return make_error(ErrorCode::OutOfRange, "select_group: group " + std::to_string(group_index) + " >= " +
                                                 std::to_string(task_.robots[*ri].groups().size()) + " groups");
  selected_ = {*ri, group_index};
  go(Op::SelectGroup);
  return {};
}

Status AuthoringSession::assign_robot_action(RobotClip clip) {
  if (auto st = allow(Op::AssignRobotAction); !st) return st;
  auto st = task_.robots[selected_->first].assign_action(selected_->second, std::move(clip), task_.clip.rate_hz);
  if (!st) return st;  // stay in RobotAuthoring so the user can redo
  selected_.reset();
  go(Op::AssignRobotAction);
  return {};
}

Status AuthoringSession::cancel_robot_authoring() {
  if (auto st = allow(Op::CancelRobotAuthoring); !st) return st;
  selected_.reset();
  go(Op::CancelRobotAuthoring);
  return {};
}

Status AuthoringSession::preview() {
  if (auto st = allow(Op::Preview); !st) return st;
  if (task_.clip.empty()) return make_error(ErrorCode::EmptyClip, "preview: the clip is empty");
  go(Op::Preview);
  return {};
}

Result<PreviewFrame> AuthoringSession::preview_at(double t) const {
  if (mode_ != Mode::Preview) return make_error(ErrorCode::NotAllowed, "preview_at is only allowed in Preview mode");
  const double t0 = task_.clip.frames.front().t;
  if (t < 0.0 || t > task_.clip.duration() + 1e-9)
    return make_error(ErrorCode::OutOfRange, "preview_at: t outside [0, " + std::to_string(task_.clip.duration()) + "] s");
  PreviewFrame out{t, sample_at(task_.clip, t0 + t), {}};
  const std::size_t idx = task_.clip.index_at(t0 + t);
  for (const auto& ts : task_.robots) {
    std::optional<Eigen::VectorXd> q;
    for (const auto& [gi, rc] : ts.actions()) {
      const auto& g = ts.groups()[gi];
      const double gs = task_.clip.frames[g.begin].t - t0;
      const double ge = task_.clip.frames[g.end - 1].t - t0;
      if (g.type == GroupType::Synchronize && idx >= g.begin && idx < g.end)
        q = rc.sample(ge > gs ? (t - gs) / (ge - gs) : 1.0);
      else if (g.type == GroupType::Trigger && t >= ge && t <= ge + rc.duration())
        q = rc.sample(rc.duration() > 0 ? (t - ge) / rc.duration() : 1.0);
    }
    out.robot_q.push_back(std::move(q));
  }
  return out;
}

Status AuthoringSession::stop_preview() {
  if (auto st = allow(Op::StopPreview); !st) return st;
  go(Op::StopPreview);
  return {};
}

Status AuthoringSession::act(const ModelConfig& cfg) {
  if (auto st = allow(Op::Act); !st) return st;
  auto m = CollaborationModel::create(task_, cfg);
  if (!m) return m.error();
  model_.emplace(std::move(*m));
  go(Op::Act);
  return {};
}

Result<std::vector<Event>> AuthoringSession::push(const MotionFrame& frame) {
  if (mode_ != Mode::Action) return make_error(ErrorCode::NotAllowed, "push is only allowed in Action mode");
  auto ev = model_->push(frame);
  model_->current_position(task_.current_group, task_.current_progress);
  return ev;
}

std::optional<TriggerScore> AuthoringSession::trigger_score(std::size_t robot) const {
  if (mode_ != Mode::Action || !model_) return std::nullopt;
  return model_->trigger_score(robot);
}

namespace {

/// "2", "7.5": a number of the teaching notes.
std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}
std::string seconds_text(double s) { return number_text(s) + " s"; }

}  // namespace

Result<TeachOutcome> AuthoringSession::teach_missed(const std::string& robot, double within_s) {
  if (auto st = allow(Op::TeachMissed); !st) return st.error();
  auto ri = find_robot(task_, robot);
  if (!ri) return ri.error();
  TeachOutcome out;
  auto found = model_->teach_missed(robot, out.events, within_s);
  if (!found) return found.error();
  model_->current_position(task_.current_group, task_.current_progress);
  if (!*found) {
    out.note = "no performance of the group in the last " + seconds_text(within_s) +
               " that lasts and moves enough to learn from; nothing stored";
    if (within_s < kTeachMaxSearchSeconds)
      out.note += " (if the gesture ended earlier, say so with within=S, up to " + seconds_text(kTeachMaxSearchSeconds) + ")";
    return out;
  }
  const double ago = (*found)->ended_s_ago;
  const std::string when = "ended " + seconds_text(ago) + " before the command";
  if (!(*found)->ended_in_search) {  // the user stood still after it: the match's held end was cut
    const double reach = std::ceil(ago + 0.5);
    out.note = "the best match of the group " + when + ", before the last " + seconds_text(within_s) + ": nothing stored";
    if (reach <= kTeachMaxSearchSeconds) out.note += " (if that was the gesture, say so with within=" + number_text(reach) + ")";
    return out;
  }
  if ((*found)->score <= kTeachMinScore) {
    out.note = "the performance (" + when + ") already matches the group (score " +
               std::to_string((*found)->score).substr(0, 4) + " <= " + std::to_string(kTeachMinScore).substr(0, 3) +
               "): missed for its timing, not its shape; nothing stored";
    return out;
  }
  auto& ts = task_.robots[*ri];
  const long ui = ts.user_index(model_->sequence(*ri)[(*found)->group]);
  auto& frames = (*found)->frames;
  const Status added = ui < 0 ? Status(make_error(ErrorCode::OutOfRange, "not a user group"))
                              : ts.add_example(static_cast<std::size_t>(ui), frames, task_.clip.rate_hz);
  if (!added) {
    out.note = "the performance (" + when + ") was not stored: " + added.error().message;
    return out;
  }
  const std::size_t n = frames.size();
  if (auto st = model_->add_example(robot, (*found)->group, std::move(frames)); !st) return st.error();
  out.stored = true;
  const std::string k = std::to_string(ts.groups()[static_cast<std::size_t>(ui)].examples.size());
  out.note = "stored as example " + k + " of group '" + ts.groups()[static_cast<std::size_t>(ui)].name + "' (" +
             std::to_string(n) + " frames, " + when + "; to undo: clear_examples step_index=" + std::to_string(ui) +
             " example=" + k + ")";
  return out;
}

Status AuthoringSession::stop_action() {
  if (auto st = allow(Op::StopAction); !st) return st;
  model_.reset();
  go(Op::StopAction);
  return {};
}

}  // namespace hrc::collaboration
