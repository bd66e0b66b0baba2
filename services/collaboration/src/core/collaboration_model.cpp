#include "core/collaboration_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <string>

#include "core/performance_locator.hpp"
#include "core/stream_resampler.hpp"

namespace hrc::collaboration {

Result<std::size_t> find_robot(const AuthoredTask& task, const std::string& robot) {
  for (std::size_t i = 0; i < task.robots.size(); ++i)
    if (task.robots[i].robot() == robot) return i;
  return make_error(ErrorCode::NotFound, "no robot named '" + robot + "'");
}

Status validate(const ModelConfig& cfg) {
  if (auto st = validate(cfg.trigger); !st) return st;
  if (auto st = validate(cfg.progress); !st) return st;
  if (!(cfg.sync_complete > 0.0) || cfg.sync_complete > 1.0)
    return make_error(ErrorCode::InvalidArgument, "sync_complete must be in (0, 1]");
  if (!(cfg.max_gap_s > 0.0) || cfg.max_gap_s > 10.0)
    return make_error(ErrorCode::InvalidArgument, "max_gap_s must be in (0, 10]");
  if (!(cfg.max_bridge_s >= cfg.max_gap_s) || cfg.max_bridge_s > 60.0)
    return make_error(ErrorCode::InvalidArgument, "max_bridge_s must be in [max_gap_s, 60]");
  return {};
}

std::vector<bool> superseded_reports(const std::vector<Event>& events) {
  // Batches are a handful of events: a linear scan over the later kept reports, no copies.
  struct Key { const std::string* robot; std::size_t group; bool setpoint; };
  std::vector<bool> skip(events.size(), false);
  std::vector<Key> later;
  for (std::size_t k = events.size(); k-- > 0;) {
    std::optional<Key> key;
    if (const auto* sp = std::get_if<SyncProgress>(&events[k])) key = Key{&sp->robot, sp->group, false};
    if (const auto* rc = std::get_if<RobotCommand>(&events[k]); rc && rc->kind == RobotCommand::Kind::Setpoint)
      key = Key{&rc->robot, rc->group, true};
    if (!key) continue;
    skip[k] = std::any_of(later.begin(), later.end(), [&](const Key& o) {
      return o.group == key->group && o.setpoint == key->setpoint && *o.robot == *key->robot;
    });
    if (!skip[k]) later.push_back(*key);
  }
  return skip;
}

namespace {

constexpr int kRestartFrames = 3;  // frames in a row on a clock that went back before a restart

struct CompiledGroup {
  Group group;
  std::optional<TriggerDetector> trigger;
  JointProjection templates;  // the trigger's projection and own curves (teaching locates with them)
  std::optional<ProgressEstimator> progress;
  std::optional<RobotClip> action;
  // Expected-time acceptance (TriggerConfig::expect_*): authored seconds from the moment the
  // detector is armed to the gesture's end, when armed on activation and when armed ahead while the
  // preceding Synchronize / Empty group runs; the anchor is the first frame after arming.
  double expect_own_s{0.0}, expect_ahead_s{0.0}, expect_s{0.0};
  bool expect_pending{false};
};

// One PCA (Algorithm 1) over the group and its examples; one template curve each.
/// The performances of a Trigger group: its stretch of the clip, then its examples (9 x n each).
std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>> performances(const MotionClip& clip, const Group& g) {
  std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>> parts{to_matrix(clip, g.begin, g.end)};
  for (const auto& e : g.examples) {
    Eigen::Matrix<double, 9, Eigen::Dynamic> m(9, static_cast<Eigen::Index>(e.size()));
    for (std::size_t i = 0; i < e.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = e[i];
    parts.push_back(std::move(m));
  }
  return parts;
}

struct Runner {
  std::string robot;
  std::vector<Group> seq;
  std::vector<CompiledGroup> groups;
  std::size_t current{0};
  bool lookahead_armed{false};
  bool done_reported{false};
};

}  // namespace

struct CollaborationModel::Impl {
  ModelConfig cfg;
  double rate_hz{kDefaultClipRateHz};
  std::vector<Runner> runners;
  StreamResampler resampler{kDefaultClipRateHz};
  MotionClip clip;            // the task's clip (recompiling a group with a new example)
  std::deque<Vec9> recent;    // the last recent_cap stepped frames (teaching from a miss)
  std::size_t recent_cap{0};
  double last_t{0.0};         // time of the last stepped frame
  TrackingGap gaps{0.5};      // tracking loss (gap_policy Bridge)
  std::optional<Vec9> last_tracked;  // gap_policy Hold
  std::optional<double> latest_t;    // latest finite frame time received
  int frames_back{0};                // consecutive frames on a clock that went back

  void restart_stream();
  bool admit(MotionFrame& frame, std::vector<Event>& ev);

  void compile_trigger(CompiledGroup& cg);
  void fire(Runner& r, std::size_t idx, double t, double distance, std::vector<Event>& ev);
  void activate(Runner& r, std::size_t idx, double t, std::vector<Event>& ev, bool keep_trigger);
  void step(Runner& r, const MotionFrame& f, std::vector<Event>& ev);
  void complete(Runner& r, double t, std::vector<Event>& ev);
  bool next_is_trigger(const Runner& r) const {
    return r.current + 1 < r.groups.size() && r.groups[r.current + 1].trigger.has_value();
  }
  /// The Trigger group the robot waits for: the active one, or the next one watched ahead.
  static std::optional<std::size_t> awaited_trigger(const Runner& r) {
    if (r.current >= r.groups.size()) return std::nullopt;
    if (r.groups[r.current].trigger) return r.current;
    if (r.lookahead_armed) return r.current + 1;
    return std::nullopt;
  }
};

void CollaborationModel::Impl::activate(Runner& r, std::size_t idx, double t, std::vector<Event>& ev,
                                        bool keep_trigger) {
  r.current = idx;
  r.lookahead_armed = false;
  if (idx >= r.groups.size()) {
    if (!r.done_reported) ev.push_back(TaskCompleted{r.robot, t});
    r.done_reported = true;
    return;
  }
  auto& g = r.groups[idx];
  if (g.trigger && !keep_trigger) {
    g.trigger->reset();
    g.expect_s = g.expect_own_s;
    g.expect_pending = cfg.trigger.expect_max_score > 0.0;
  }
  if (g.progress) g.progress->reset();
  ev.push_back(GroupActivated{r.robot, idx, g.group.name, g.group.type, t});
  if (!g.trigger && cfg.lookahead_trigger && next_is_trigger(r)) {
    auto& next = r.groups[idx + 1];
    next.trigger->reset();
    next.expect_s = next.expect_ahead_s;
    next.expect_pending = cfg.trigger.expect_max_score > 0.0;
    r.lookahead_armed = true;
  }
}

void CollaborationModel::Impl::compile_trigger(CompiledGroup& cg) {
  // One template per performance: the group and its examples (beyond the paper).
  const auto parts = performances(clip, cg.group);
  cg.templates = pca_project_joint(parts);
  cg.trigger.emplace(cg.templates.projection, cg.templates.curves, cfg.trigger, clip.rate_hz);
  if (cfg.trigger.spatial_check > 0.0) cg.trigger->set_spatial_check(parts, cfg.trigger.spatial_check);  // unprojected
  if (cfg.trigger.plane_max_out > 0.0) {  // out-of-plane gate: as far across the plane as the authored performances
    double ref = 0.0;
    for (const auto& part : parts) ref = std::max(ref, off_plane_share(cg.templates.projection, part));
    cg.trigger->set_plane_reference(ref);
  }
  // A detector rebuilt while acting (add_example, set_examples) is told its expected time again at
  // its next frame, from then (activation sets expect_s and re-arms it the same way).
  cg.expect_pending = cfg.trigger.expect_max_score > 0.0;
  recent_cap = std::max(recent_cap, teach_history_frames(cg.templates.curves, clip.rate_hz, kTeachMaxSearchSeconds));
}

// Trigger group idx fired at t: the robot action starts and the next group is activated (from a
// Synchronize / Empty group watching ahead, that group is reported complete first).
void CollaborationModel::Impl::fire(Runner& r, std::size_t idx, double t, double distance, std::vector<Event>& ev) {
  if (idx != r.current) {
    const auto& cur = r.groups[r.current].group;
    ev.push_back(SyncProgress{r.robot, r.current, cur.name, cur.type, 1.0, t});
  }
  const auto& tg = r.groups[idx];
  ev.push_back(TriggerFired{r.robot, idx, tg.group.name, t, distance});
  if (tg.action)
    ev.push_back(RobotCommand{r.robot, idx, RobotCommand::Kind::StartAction, tg.action->command,
                              tg.action->q.empty() ? Eigen::VectorXd{} : tg.action->q.front(), t});
  activate(r, idx + 1, t, ev, false);
}

void CollaborationModel::Impl::complete(Runner& r, double t, std::vector<Event>& ev) {
  const bool keep = r.lookahead_armed;
  activate(r, r.current + 1, t, ev, keep);
}

// The tracker's clock went back (a restarted tracker): a new stream. Matches and confirmation
// waits on the old clock cannot continue on the new one, so the armed detectors start afresh, as at
// activation; progress keeps its alignment (it does not use time).
void CollaborationModel::Impl::restart_stream() {
  resampler.reset();
  gaps = TrackingGap(cfg.max_gap_s);
  last_tracked.reset();
  recent.clear();
  for (auto& r : runners)
    if (const auto idx = awaited_trigger(r)) {
      r.groups[*idx].trigger->reset();
      r.groups[*idx].expect_pending = cfg.trigger.expect_max_score > 0.0;
    }
}

// Before a frame is stepped: the tracker's clock (a restart) and tracking loss (gap_policy).
// False if the frame is not stepped; with Hold, an untracked frame becomes the last tracked one.
bool CollaborationModel::Impl::admit(MotionFrame& frame, std::vector<Event>& ev) {
  if (std::isfinite(frame.t)) {
    // A clock that went back: a restart only after kRestartFrames frames in a row on the new clock,
    // so a second publisher with another clock interleaving its frames is dropped, not followed.
    if (latest_t && frame.t < *latest_t - cfg.max_gap_s) {
      if (++frames_back < kRestartFrames) return false;
      ev.push_back(StreamRestarted{frame.t, *latest_t});
      restart_stream();
      latest_t = frame.t;
    } else {
      latest_t = latest_t ? std::max(*latest_t, frame.t) : frame.t;
    }
    frames_back = 0;
  }
  switch (cfg.gap_policy) {
    case GapPolicy::Raw: return true;
    case GapPolicy::Hold:
      if (is_tracked(frame)) last_tracked = frame.v;
      else if (last_tracked && std::isfinite(frame.t)) frame.v = *last_tracked;
      else return false;
      return true;
    case GapPolicy::Bridge: break;
  }
  switch (gaps.push(frame)) {
    case GapStep::Track: return true;
    case GapStep::Skip: return false;
    case GapStep::Lost: ev.push_back(TrackingLost{frame.t, gaps.last_tracked()}); return false;
    case GapStep::Restored:
      ev.push_back(TrackingRestored{frame.t, gaps.gap_s()});
      if (gaps.gap_s() > cfg.max_bridge_s) resampler.reset();  // too long to make up: continue from here
      return true;
  }
  return false;
}

void CollaborationModel::Impl::step(Runner& r, const MotionFrame& f, std::vector<Event>& ev) {
  if (r.current >= r.groups.size()) return;
  auto& g = r.groups[r.current];
  auto feed = [&](CompiledGroup& tg) {
    if (tg.expect_pending) {
      tg.trigger->expect(tg.expect_s, f.t);
      tg.expect_pending = false;
    }
    return tg.trigger->push(f.t, f.v);
  };
  if (g.trigger) {
    if (auto d = feed(g)) fire(r, r.current, f.t, d->distance, ev);
    return;
  }
  const double p = g.progress->push(f.v);
  ev.push_back(SyncProgress{r.robot, r.current, g.group.name, g.group.type, p, f.t});
  if (g.action)
    ev.push_back(RobotCommand{r.robot, r.current, RobotCommand::Kind::Setpoint, g.action->command,
                              g.action->sample(p), f.t});
  if (r.lookahead_armed) {
    auto& next = r.groups[r.current + 1];
    if (auto d = feed(next)) {
      fire(r, r.current + 1, f.t, d->distance, ev);
      return;
    }
  }
  if (p >= cfg.sync_complete) complete(r, f.t, ev);
}

CollaborationModel::CollaborationModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollaborationModel::CollaborationModel(CollaborationModel&&) noexcept = default;
CollaborationModel& CollaborationModel::operator=(CollaborationModel&&) noexcept = default;
CollaborationModel::~CollaborationModel() = default;

Result<CollaborationModel> CollaborationModel::create(const AuthoredTask& task, ModelConfig cfg) {
  if (task.max_speedup) cfg.trigger.max_speedup = *task.max_speedup;  // authored with the task
  if (auto st = validate(cfg); !st) return st.error();
  if (task.clip.size() < 2) return make_error(ErrorCode::EmptyClip, "task '" + task.name + "' has no clip");
  if (task.robots.empty()) return make_error(ErrorCode::InvalidArgument, "task has no robot");
  auto impl = std::make_unique<Impl>();
  impl->cfg = cfg;
  impl->rate_hz = task.clip.rate_hz;
  impl->resampler = StreamResampler(task.clip.rate_hz);
  impl->gaps = TrackingGap(cfg.max_gap_s);
  impl->clip = task.clip;
  for (std::size_t ri = 0; ri < task.robots.size(); ++ri) {
    const auto& ts = task.robots[ri];
    Runner r;
    r.robot = ts.robot();
    r.seq = ts.full_sequence(task.clip.size());
    for (const auto& g : r.seq) {
      if (g.begin >= g.end || g.end > task.clip.size())
        return make_error(ErrorCode::OutOfRange, "group [" + std::to_string(g.begin) + ", " + std::to_string(g.end) +
                                                     ") outside clip of " + std::to_string(task.clip.size()) + " frames");
      CompiledGroup cg{g, std::nullopt, {}, std::nullopt, std::nullopt};
      if (g.type == GroupType::Trigger) {
        impl->compile_trigger(cg);
        cg.expect_own_s = static_cast<double>(g.end - g.begin) / task.clip.rate_hz;
        const std::size_t prev_begin = r.groups.empty() ? g.begin : r.groups.back().group.begin;
        cg.expect_ahead_s = static_cast<double>(g.end - prev_begin) / task.clip.rate_hz;
      } else {
        const auto pg = pca_project(to_matrix(task.clip, g.begin, g.end));
        cg.progress.emplace(pg.projection, pg.curve, cfg.progress);
      }
      const long ui = ts.user_index(g);
      if (ui >= 0)
        if (auto it = ts.actions().find(static_cast<std::size_t>(ui)); it != ts.actions().end())
          cg.action = it->second;
      r.groups.push_back(std::move(cg));
    }
    impl->runners.push_back(std::move(r));
  }
  CollaborationModel model(std::move(impl));
  for (std::size_t ri = 0; ri < task.robots.size(); ++ri) {
    const std::size_t start = ri < task.current_group.size() ? task.current_group[ri] : 0;
    const double progress = ri < task.current_progress.size() ? task.current_progress[ri] : 0.0;
    if (auto st = model.set_current_group(task.robots[ri].robot(), start, progress); !st) return st.error();
  }
  return model;
}

void CollaborationModel::push(const MotionFrame& input, std::vector<Event>& events) {
  MotionFrame frame = input;
  if (!impl_->admit(frame, events)) return;
  auto run = [&](const MotionFrame& f) {
    impl_->recent.push_back(f.v);
    if (impl_->recent.size() > impl_->recent_cap) impl_->recent.pop_front();
    impl_->last_t = f.t;
    for (auto& r : impl_->runners) impl_->step(r, f, events);
  };
  if (impl_->cfg.resample_stream)
    impl_->resampler.push(frame, run);
  else
    run(frame);
}

std::vector<Event> CollaborationModel::push(const MotionFrame& frame) {
  std::vector<Event> ev;
  push(frame, ev);
  return ev;
}

Result<std::optional<MissedPerformance>> CollaborationModel::teach_missed(const std::string& robot,
                                                                          std::vector<Event>& events, double within_s) {
  if (!(within_s > 0.0 && within_s <= kTeachMaxSearchSeconds)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "teach_missed: within=%g s is outside (0, %g] seconds", within_s, kTeachMaxSearchSeconds);
    return make_error(ErrorCode::OutOfRange, buf);
  }
  auto it = std::find_if(impl_->runners.begin(), impl_->runners.end(), [&](const Runner& r) { return r.robot == robot; });
  if (it == impl_->runners.end()) return make_error(ErrorCode::NotFound, "no robot named '" + robot + "'");
  Runner& r = *it;
  if (r.current >= r.groups.size())
    return make_error(ErrorCode::NotAllowed, "teach_missed: robot '" + robot + "' has completed its task");
  const auto awaited = Impl::awaited_trigger(r);
  if (!awaited) {
    const auto& cur = r.groups[r.current].group;
    const std::string why = impl_->next_is_trigger(r) ? "; the Trigger group after it is not watched yet" : " and no Trigger group follows";
    return make_error(ErrorCode::NotAllowed, "teach_missed: robot '" + robot + "' is not waiting for a Trigger group (group " +
                                                 std::to_string(r.current) + " '" + cur.name + "' is " + to_string(cur.type) +
                                                 why + ")");
  }
  const std::size_t idx = *awaited;
  const CompiledGroup& tg = r.groups[idx];
  const std::vector<Vec9> stream(impl_->recent.begin(), impl_->recent.end());
  const auto search = static_cast<std::size_t>(std::ceil(within_s * impl_->clip.rate_hz));
  const auto loc = locate_performance(tg.templates.projection, tg.templates.curves, stream,
                                      stream.size() > search ? stream.size() - search : 0,
                                      impl_->cfg.trigger.min_duration_ratio, impl_->cfg.trigger.max_speedup);
  std::optional<MissedPerformance> out;
  if (loc)
    out = MissedPerformance{robot, idx, std::vector<Vec9>(stream.begin() + static_cast<std::ptrdiff_t>(loc->begin),
                                                          stream.begin() + static_cast<std::ptrdiff_t>(loc->end)),
                            loc->cost, teach_score(loc->cost, impl_->cfg.trigger, tg.templates.projection),
                            static_cast<double>(stream.size() - loc->end) / impl_->clip.rate_hz, loc->ended_in_search};
  impl_->fire(r, idx, impl_->last_t, loc ? loc->cost : 0.0, events);
  return out;
}

Status CollaborationModel::add_example(const std::string& robot, std::size_t group, std::vector<Vec9> frames) {
  for (auto& r : impl_->runners) {
    if (r.robot != robot) continue;
    if (group >= r.groups.size() || !r.groups[group].trigger)
      return make_error(ErrorCode::OutOfRange, "add_example: group " + std::to_string(group) + " of robot '" + robot +
                                                   "' is not a Trigger group");
    if (frames.size() < 2) return make_error(ErrorCode::InvalidArgument, "add_example: fewer than 2 frames");
    auto& cg = r.groups[group];
    cg.group.examples.push_back(std::move(frames));
    impl_->compile_trigger(cg);
    return {};
  }
  return make_error(ErrorCode::NotFound, "no robot named '" + robot + "'");
}

Status CollaborationModel::set_examples(const std::string& robot, std::size_t group,
                                        std::vector<std::vector<Vec9>> examples) {
  for (auto& r : impl_->runners) {
    if (r.robot != robot) continue;
    if (group >= r.groups.size())
      return make_error(ErrorCode::OutOfRange, "set_examples: group " + std::to_string(group) + " of robot '" + robot +
                                                   "' is out of range");
    auto& cg = r.groups[group];
    if (!cg.trigger) return {};
    cg.group.examples = std::move(examples);
    impl_->compile_trigger(cg);
    return {};
  }
  return make_error(ErrorCode::NotFound, "no robot named '" + robot + "'");
}

void CollaborationModel::current_position(std::vector<std::size_t>& groups, std::vector<double>& progress) const {
  const auto& rs = impl_->runners;
  groups.resize(rs.size());
  progress.resize(rs.size());
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const Runner& r = rs[i];
    groups[i] = r.current;
    progress[i] = r.current < r.groups.size() && r.groups[r.current].progress ? r.groups[r.current].progress->progress() : 0.0;
  }
}

std::vector<std::size_t> CollaborationModel::current_groups() const {
  std::vector<std::size_t> groups;
  std::vector<double> progress;
  current_position(groups, progress);
  return groups;
}

std::vector<double> CollaborationModel::current_progress() const {
  std::vector<std::size_t> groups;
  std::vector<double> progress;
  current_position(groups, progress);
  return progress;
}

Status CollaborationModel::set_current_group(const std::string& robot, std::size_t group, double progress) {
  if (!(progress >= 0.0 && progress <= 1.0))
    return make_error(ErrorCode::OutOfRange, "progress " + std::to_string(progress) + " of robot '" + robot + "' outside [0, 1]");
  for (auto& r : impl_->runners) {
    if (r.robot != robot) continue;
    if (group > r.groups.size())
      return make_error(ErrorCode::OutOfRange, "group " + std::to_string(group) + " > " +
                                                   std::to_string(r.groups.size()) + " groups of robot '" + robot + "'");
    std::vector<Event> ignored;
    r.done_reported = false;
    impl_->activate(r, group, 0.0, ignored, false);
    if (group < r.groups.size() && r.groups[group].progress) r.groups[group].progress->reset(1.0, progress);
    return {};
  }
  return make_error(ErrorCode::NotFound, "no robot named '" + robot + "'");
}

std::optional<TriggerScore> CollaborationModel::trigger_score(std::size_t robot) const {
  if (robot >= impl_->runners.size()) return std::nullopt;
  const auto& r = impl_->runners[robot];
  const auto idx = Impl::awaited_trigger(r);
  if (!idx) return std::nullopt;
  const auto& g = r.groups[*idx];
  if (!g.trigger || g.trigger->frames_since_reset() == 0) return std::nullopt;
  return TriggerScore{*idx, g.group.name, g.trigger->last_score(), g.trigger->last_acceptance(), *idx != r.current,
                      g.trigger->last_gate()};
}

const std::vector<Group>& CollaborationModel::sequence(std::size_t robot) const {
  return impl_->runners.at(robot).seq;
}

std::size_t CollaborationModel::robot_count() const { return impl_->runners.size(); }

}  // namespace hrc::collaboration
