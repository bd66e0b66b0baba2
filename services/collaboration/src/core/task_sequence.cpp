#include "core/task_sequence.hpp"

#include <algorithm>
#include <cmath>

namespace hrc::collaboration {

const char* to_string(GroupType type) {
  switch (type) {
    case GroupType::Trigger: return "trigger";
    case GroupType::Synchronize: return "synchronize";
    case GroupType::Empty: return "empty";
  }
  return "?";
}

Result<GroupType> parse_group_type(const std::string& s) {
  if (s == "trigger") return GroupType::Trigger;
  if (s == "synchronize" || s == "sync") return GroupType::Synchronize;
  if (s == "empty") return GroupType::Empty;
  return make_error(ErrorCode::Parse, "group type '" + s + "' (allowed: trigger, synchronize, empty)");
}

Eigen::VectorXd RobotClip::sample(double progress) const {
  if (q.empty()) return {};
  const double tt = t.front() + std::clamp(progress, 0.0, 1.0) * duration();
  auto it = std::upper_bound(t.begin(), t.end(), tt);
  if (it == t.begin()) return q.front();
  if (it == t.end()) return q.back();
  const auto k = static_cast<std::size_t>(it - t.begin());
  const double w = (tt - t[k - 1]) / (t[k] - t[k - 1]);
  return (1.0 - w) * q[k - 1] + w * q[k];
}

Status validate(const RobotClip& clip) {
  if (clip.t.size() != clip.q.size())
    return make_error(ErrorCode::InvalidArgument, "robot clip: t and q sizes differ");
  for (std::size_t k = 0; k < clip.t.size(); ++k) {
    if (k > 0 && !(clip.t[k] > clip.t[k - 1]))
      return make_error(ErrorCode::InvalidArgument, "robot clip: times must increase (sample " +
                                                        std::to_string(k) + ")");
    if (clip.q[k].size() != clip.q.front().size())
      return make_error(ErrorCode::InvalidArgument, "robot clip: joint vectors differ in size");
  }
  return {};
}

Status TaskSequence::add_group(Group g, std::size_t clip_size) {
  if (clip_size == 0) return make_error(ErrorCode::EmptyClip, "cannot group: the clip is empty");
  if (g.type == GroupType::Empty)
    return make_error(ErrorCode::InvalidArgument, "Empty groups are created automatically");
  if (!g.examples.empty())
    return make_error(ErrorCode::InvalidArgument, "group '" + g.name + "': examples are added with add_example");
  if (g.begin >= g.end)
    return make_error(ErrorCode::InvalidArgument, "group '" + g.name + "' is empty (begin >= end)");
  if (g.end > clip_size)
    return make_error(ErrorCode::OutOfRange, "group '" + g.name + "' [" + std::to_string(g.begin) +
                                                 ", " + std::to_string(g.end) + ") outside clip of " +
                                                 std::to_string(clip_size) + " frames");
  for (const auto& o : groups_)
    if (g.begin < o.end && o.begin < g.end)
      return make_error(ErrorCode::Overlap, "group '" + g.name + "' overlaps group '" + o.name + "'");
  auto it = std::lower_bound(groups_.begin(), groups_.end(), g.begin,
                             [](const Group& a, std::size_t b) { return a.begin < b; });
  const auto idx = static_cast<std::size_t>(it - groups_.begin());
  groups_.insert(it, std::move(g));
  std::map<std::size_t, RobotClip> shifted;
  for (auto& [k, v] : actions_) shifted.emplace(k >= idx ? k + 1 : k, std::move(v));
  actions_ = std::move(shifted);
  return {};
}

Status TaskSequence::ungroup(std::size_t frame) {
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    if (frame >= groups_[i].begin && frame < groups_[i].end) {
      groups_.erase(groups_.begin() + static_cast<std::ptrdiff_t>(i));
      std::map<std::size_t, RobotClip> shifted;
      for (auto& [k, v] : actions_)
        if (k != i) shifted.emplace(k > i ? k - 1 : k, std::move(v));
      actions_ = std::move(shifted);
      return {};
    }
  }
  return make_error(ErrorCode::NotFound, "no group contains frame " + std::to_string(frame));
}

Status TaskSequence::assign_action(std::size_t index, RobotClip clip, double clip_rate_hz) {
  if (index >= groups_.size())
    return make_error(ErrorCode::OutOfRange, "group index " + std::to_string(index) + " >= " +
                                                 std::to_string(groups_.size()) + " groups");
  if (auto st = validate(clip); !st) return st;
  const auto& g = groups_[index];
  if (g.type == GroupType::Synchronize) {
    const double want = static_cast<double>(g.size() - 1) / clip_rate_hz;
    if (std::abs(clip.duration() - want) > 1.0 / clip_rate_hz + 1e-9)
      return make_error(ErrorCode::InvalidArgument,
                        "robot clip lasts " + std::to_string(clip.duration()) + " s but synchronize group '" +
                            g.name + "' lasts " + std::to_string(want) + " s");
  }
  actions_[index] = std::move(clip);
  return {};
}

Status TaskSequence::add_example(std::size_t index, std::vector<Vec9> frames, double clip_rate_hz) {
  if (index >= groups_.size())
    return make_error(ErrorCode::OutOfRange, "example: group index " + std::to_string(index) + " >= " +
                                                 std::to_string(groups_.size()) + " groups");
  auto& g = groups_[index];
  if (g.type != GroupType::Trigger)
    return make_error(ErrorCode::InvalidArgument, "example: group '" + g.name + "' is a " + to_string(g.type) +
                                                      " group; only trigger groups take examples");
  if (g.examples.size() >= kMaxExamples)
    return make_error(ErrorCode::OutOfRange, "example: group '" + g.name + "' already has " +
                                                 std::to_string(kMaxExamples) + " examples (the most allowed)");
  const double ratio = static_cast<double>(frames.size()) / static_cast<double>(g.size());
  if (frames.size() < 2 || ratio < kExampleMinRatio || ratio > kExampleMaxRatio)
    return make_error(ErrorCode::OutOfRange,
                      "example: " + std::to_string(frames.size()) + " frames (" +
                          std::to_string(static_cast<double>(frames.size()) / clip_rate_hz) + " s) for group '" + g.name +
                          "' of " + std::to_string(g.size()) + " frames; allowed " + std::to_string(kExampleMinRatio) +
                          "-" + std::to_string(kExampleMaxRatio) + " x the group's length");
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (!frames[i].allFinite())
      return make_error(ErrorCode::InvalidArgument, "example: frame " + std::to_string(i) + " is not finite");
  g.examples.push_back(std::move(frames));
  return {};
}

Status TaskSequence::clear_examples(std::size_t index) {
  if (index >= groups_.size())
    return make_error(ErrorCode::OutOfRange, "clear_examples: group index " + std::to_string(index) + " >= " +
                                                 std::to_string(groups_.size()) + " groups");
  groups_[index].examples.clear();
  return {};
}

Status TaskSequence::remove_example(std::size_t index, std::size_t example) {
  if (index >= groups_.size())
    return make_error(ErrorCode::OutOfRange, "clear_examples: group index " + std::to_string(index) + " >= " +
                                                 std::to_string(groups_.size()) + " groups");
  auto& ex = groups_[index].examples;
  if (example >= ex.size())
    return make_error(ErrorCode::OutOfRange, "clear_examples: group '" + groups_[index].name + "' has " +
                                                 std::to_string(ex.size()) + " examples; there is no example " +
                                                 std::to_string(example + 1));
  ex.erase(ex.begin() + static_cast<std::ptrdiff_t>(example));
  return {};
}

void TaskSequence::on_trim(std::size_t begin, std::size_t end) {
  std::vector<Group> kept;
  std::map<std::size_t, RobotClip> acts;
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    auto g = groups_[i];
    if (g.begin < begin || g.end > end) continue;
    g.begin -= begin;
    g.end -= begin;
    if (auto it = actions_.find(i); it != actions_.end()) acts.emplace(kept.size(), it->second);
    kept.push_back(std::move(g));
  }
  groups_ = std::move(kept);
  actions_ = std::move(acts);
}

std::vector<Group> TaskSequence::full_sequence(std::size_t clip_size) const {
  std::vector<Group> out;
  std::size_t pos = 0;
  int empties = 0;
  auto filler = [&](std::size_t b, std::size_t e) {
    out.push_back({"empty" + std::to_string(++empties), GroupType::Empty, b, e});
  };
  for (const auto& g : groups_) {
    if (g.begin > pos) filler(pos, g.begin);
    out.push_back(g);
    pos = g.end;
  }
  if (pos < clip_size) filler(pos, clip_size);
  return out;
}

long TaskSequence::user_index(const Group& g) const {
  for (std::size_t i = 0; i < groups_.size(); ++i)
    if (groups_[i].begin == g.begin && groups_[i].end == g.end && g.type != GroupType::Empty)
      return static_cast<long>(i);
  return -1;
}

}  // namespace hrc::collaboration
