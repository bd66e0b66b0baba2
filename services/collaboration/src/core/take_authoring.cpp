#include "core/take_authoring.hpp"

#include <algorithm>
#include <cmath>

#include "core/tracking_dropouts.hpp"

namespace hrc::collaboration {

Result<MotionClip> resample_recorded(MotionClip clip, double rate) {
  fill_untracked(clip, GapPolicy::Bridge);
  return resample(clip, rate);
}

Result<AuthoredTask> task_from_take(const Take& take, const std::string& name, const std::vector<std::string>& robots) {
  if (robots.empty()) return make_error(ErrorCode::InvalidArgument, "a task needs at least one robot");
  for (auto it = robots.begin(); it != robots.end(); ++it)
    if (it->empty() || std::find(robots.begin(), it, *it) != it)
      return make_error(ErrorCode::InvalidArgument, it->empty() ? "a robot name is empty" : "robot '" + *it + "' is named twice");
  auto clip = resample_recorded(take.clip, std::round(take.clip.rate_hz));
  if (!clip) return make_error(clip.error().code, take.name + ": " + clip.error().message);
  AuthoredTask task;
  task.name = name;
  for (const auto& robot : robots) {
    auto seq = sequence_from_labels(*clip, take.labels, robot);
    if (!seq) return make_error(seq.error().code, take.name + ": " + seq.error().message);
    task.robots.push_back(std::move(*seq));
  }
  task.clip = std::move(*clip);
  return task;
}

Result<Take> take_from_task(const AuthoredTask& task, const std::string& robot) {
  auto r = find_robot(task, robot);
  if (!r) return r.error();
  if (task.clip.empty()) return make_error(ErrorCode::InvalidArgument, "task '" + task.name + "' has no recorded clip");
  Take take;
  take.name = task.name;
  take.clip = task.clip;
  for (const auto& g : task.robots[*r].groups()) {
    if (g.type == GroupType::Empty || g.size() == 0) continue;
    take.labels.groups.push_back(
        LabelGroup{g.name, g.type, task.clip.frames[g.begin].t, task.clip.frames[g.end - 1].t, {}});
  }
  return take;
}

}  // namespace hrc::collaboration
