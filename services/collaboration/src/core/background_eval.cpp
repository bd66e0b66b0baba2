#include "core/background_eval.hpp"

#include <cmath>
#include <variant>

#include "core/tracking_gap.hpp"

namespace hrc::collaboration {

std::size_t BackgroundEval::firings() const {
  std::size_t n = 0;
  for (const auto& g : groups) n += g.firings.size();
  return n;
}

namespace {

constexpr double kNearMissLevel = 1.2;  // as the near-miss measurement of the README (item 19)

/// One group over the stream: its firings, lowest score and near misses.
Status run_group(const AuthoredTask& task, const std::string& robot, std::size_t robot_index, const MotionClip& stream,
                 const ModelConfig& cfg, BackgroundGroup& out) {
  auto model = CollaborationModel::create(task, cfg);
  if (!model) return model.error();
  if (auto st = model->set_current_group(robot, out.group); !st) return st;
  std::vector<Event> ev;
  double dip_min = INFINITY;  // lowest score since the score went below kNearMissLevel (INFINITY: not in a dip)
  for (const auto& f : stream.frames) {
    ev.clear();
    model->push(f, ev);
    bool fired = false;
    for (const auto& e : ev)
      if (const auto* t = std::get_if<TriggerFired>(&e); t && t->robot == robot && t->group == out.group) {
        out.firings.push_back(t->time);
        out.firing_scores.push_back(dip_min);
        fired = true;
      }
    if (fired) {  // awaited again, as by a task that comes back to this group
      if (auto st = model->set_current_group(robot, out.group); !st) return st;
      dip_min = INFINITY;
      continue;
    }
    const auto s = model->trigger_score(robot_index);
    if (!s || s->group != out.group) continue;
    if (s->score < out.lowest_score) {
      out.lowest_score = s->score;
      out.lowest_at = f.t;
    }
    if (s->score < kNearMissLevel) {
      dip_min = std::min(dip_min, s->score);
    } else if (std::isfinite(dip_min)) {  // a dip below the level ended without a firing
      ++out.near_misses;
      dip_min = INFINITY;
    }
  }
  return {};
}

}  // namespace

Result<BackgroundEval> evaluate_background(const AuthoredTask& task, const std::string& robot,
                                           const MotionClip& stream, const ModelConfig& cfg) {
  auto ri = find_robot(task, robot);
  if (!ri) return ri.error();
  if (stream.size() < 2) return make_error(ErrorCode::InvalidArgument, "the background stream has fewer than 2 frames");
  for (std::size_t k = 1; k < stream.size(); ++k)
    if (!(stream.frames[k].t > stream.frames[k - 1].t))
      return make_error(ErrorCode::InvalidArgument, "the background stream's time does not increase at frame " +
                                                        std::to_string(k) + " (t = " + std::to_string(stream.frames[k].t) + ")");
  BackgroundEval out;
  out.robot = robot;
  out.frames = stream.size();
  out.minutes = stream.duration() / 60.0;
  for (const auto& f : stream.frames) out.untracked += !is_tracked(f);
  const auto full = task.robots[*ri].full_sequence(task.clip.size());
  for (std::size_t g = 0; g < full.size(); ++g) {
    if (full[g].type != GroupType::Trigger) continue;
    BackgroundGroup bg;
    bg.group = g;
    bg.name = full[g].name;
    if (auto st = run_group(task, robot, *ri, stream, cfg, bg); !st)
      return make_error(st.error().code, "group '" + bg.name + "': " + st.error().message);
    out.groups.push_back(std::move(bg));
  }
  if (out.groups.empty())
    return make_error(ErrorCode::InvalidArgument, "robot '" + robot + "' of task '" + task.name + "' has no Trigger group");
  return out;
}

}  // namespace hrc::collaboration
