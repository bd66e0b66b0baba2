#include "core/eval_metrics.hpp"

#include "core/take_authoring.hpp"
#include "core/tracking_dropouts.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

namespace hrc::collaboration {

double quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const double pos = q * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (pos - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

Stats compute_stats(std::vector<double> x) {
  Stats s;
  s.n = x.size();
  if (x.empty()) return s;
  s.mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double v = 0.0;
  for (double e : x) v += (e - s.mean) * (e - s.mean);
  s.sd = x.size() > 1 ? std::sqrt(v / static_cast<double>(x.size() - 1)) : 0.0;
  s.q80 = quantile(x, 0.8);
  s.median = quantile(x, 0.5);
  s.max = *std::max_element(x.begin(), x.end());
  return s;
}

nlohmann::json to_json(const Stats& s, double scale) {
  return {{"n", s.n}, {"mean", s.mean * scale}, {"sd", s.sd * scale}, {"q80", s.q80 * scale},
          {"median", s.median * scale}, {"max", s.max * scale}};
}

namespace {

/// First time at which a knot curve reaches phase p (knots are monotone in phase).
double time_at_phase(const LabelGroup& g, double p) {
  if (g.knots.empty()) return g.start + p * (g.end - g.start);
  for (std::size_t k = 1; k < g.knots.size(); ++k) {
    const auto [t0, p0] = g.knots[k - 1];
    const auto [t1, p1] = g.knots[k];
    if (p1 >= p - 1e-12 && p1 > p0) return t0 + (t1 - t0) * std::clamp((p - p0) / (p1 - p0), 0.0, 1.0);
  }
  return g.end;
}

/// Actual progress in the author's group time for act phase p (exact labels), else p.
double author_time_fraction(const LabelGroup& author, double p) {
  if (author.knots.empty()) return p;
  return (time_at_phase(author, p) - author.start) / (author.end - author.start);
}

struct GroupTimeline {
  std::optional<double> activated, completed;
  std::vector<std::pair<double, double>> progress;  // (t, p)
  double at(double t) const {
    if (!activated || t < *activated) return 0.0;
    if (completed && t >= *completed) return 1.0;
    auto it = std::upper_bound(progress.begin(), progress.end(), t, [](double x, auto& e) { return x < e.first; });
    return it == progress.begin() ? 0.0 : std::prev(it)->second;
  }
};

// A recorded take at `rate`, its lost frames bridged as the service records them.
// Gives every Trigger group of seq one example from `take`: the frames of its labelled trigger
// group of the same name, resampled to `rate`.
Status add_examples(TaskSequence& seq, const Take& take, double rate) {
  auto clip = resample_recorded(take.clip, rate);
  if (!clip) return clip.error();
  for (std::size_t gi = 0; gi < seq.groups().size(); ++gi) {
    const Group& g = seq.groups()[gi];
    if (g.type != GroupType::Trigger) continue;
    auto lg = std::find_if(take.labels.groups.begin(), take.labels.groups.end(),
                           [&](const LabelGroup& l) { return l.name == g.name && l.type == GroupType::Trigger; });
    if (lg == take.labels.groups.end())
      return make_error(ErrorCode::NotFound, take.name + ": no trigger group '" + g.name + "' for an example");
    std::vector<Vec9> frames;
    for (std::size_t i = clip->index_at(lg->start); i <= clip->index_at(lg->end) && i < clip->size(); ++i)
      frames.push_back(clip->frames[i].v);
    if (auto st = seq.add_example(gi, std::move(frames), rate); !st)
      return make_error(st.error().code, take.name + ": " + st.error().message);
  }
  return {};
}

}  // namespace

Result<PairEval> evaluate_pair(const Take& author, const Take& act, const ModelConfig& cfg,
                               const std::vector<const Take*>& examples) {
  auto task = task_from_take(author, author.name, {"robot"});
  if (!task) return task.error();
  for (const Take* ex : examples)
    if (auto st = add_examples(task->robots[0], *ex, task->clip.rate_hz); !st) return st.error();
  auto model = CollaborationModel::create(*task, cfg);
  if (!model) return model.error();
  const auto& full = model->sequence(0);

  std::map<std::string, GroupTimeline> tl;
  std::map<std::string, double> fired;
  std::string active;
  std::vector<Event> ev;
  PairEval out{author.name, act.name, {}, {}, act.clip.size(), 0.0};
  for (const auto& f : act.clip.frames) {
    ev.clear();
    const auto t0 = std::chrono::steady_clock::now();
    model->push(f, ev);
    out.update_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& e : ev) {
      if (auto* a = std::get_if<GroupActivated>(&e)) {
        if (!active.empty()) tl[active].completed = a->time;
        active = a->name;
        tl[active].activated = a->time;
      } else if (auto* p = std::get_if<SyncProgress>(&e)) {
        tl[p->name].progress.emplace_back(p->time, p->progress);
      } else if (auto* tf = std::get_if<TriggerFired>(&e)) {
        fired.emplace(tf->name, tf->time);
      } else if (auto* done = std::get_if<TaskCompleted>(&e)) {
        if (!active.empty()) tl[active].completed = done->time;
        active.clear();
      }
    }
  }
  for (const auto& lg : act.labels.groups) {
    const bool known = std::any_of(full.begin(), full.end(), [&](const Group& g) { return g.name == lg.name; });
    if (!known) continue;  // group not authored in the author take
    if (lg.type == GroupType::Trigger) {
      TriggerOutcome to{lg.name, lg.end, std::nullopt};
      if (auto it = fired.find(lg.name); it != fired.end()) to.detected = it->second;
      out.triggers.push_back(to);
      continue;
    }
    const auto ag = std::find_if(author.labels.groups.begin(), author.labels.groups.end(),
                                 [&](const LabelGroup& g) { return g.name == lg.name; });
    ProgressOutcome po{lg.name, {}};
    for (int k = 1; k <= 100; ++k) {
      const double p = k / 100.0;
      const double t = time_at_phase(lg, p);
      const double actual = ag != author.labels.groups.end() ? author_time_fraction(*ag, p) : p;
      po.errors.push_back(std::abs(tl[lg.name].at(t) - actual));
    }
    out.progress.push_back(std::move(po));
  }
  return out;
}

nlohmann::json summarize(const std::vector<PairEval>& pairs, double window_s) {
  std::vector<double> err, perr;
  std::map<std::string, std::vector<double>> err_g, perr_g;
  std::size_t total = 0, detected = 0, within = 0, frames = 0;
  double secs = 0.0;
  for (const auto& p : pairs) {
    frames += p.frames;
    secs += p.update_seconds;
    for (const auto& t : p.triggers) {
      ++total;
      if (!t.detected) continue;
      ++detected;
      const double e = std::abs(*t.detected - t.labelled_end);
      if (e <= window_s) ++within;
      err.push_back(e);
      err_g[t.group].push_back(e);
    }
    for (const auto& g : p.progress) {
      perr.insert(perr.end(), g.errors.begin(), g.errors.end());
      auto& v = perr_g[g.group];
      v.insert(v.end(), g.errors.begin(), g.errors.end());
    }
  }
  nlohmann::json per_group = nlohmann::json::object();
  for (auto& [g, v] : err_g) per_group[g] = to_json(compute_stats(v), 1000.0);
  nlohmann::json per_sync = nlohmann::json::object();
  for (auto& [g, v] : perr_g) per_sync[g] = to_json(compute_stats(v), 100.0);
  const double rate = total ? 100.0 * static_cast<double>(detected) / static_cast<double>(total) : 0.0;
  return {
      {"pairs", pairs.size()},
      {"triggers",
       {{"total", total},
        {"detected", detected},
        {"detected_pct", rate},
        {"within_window", within},
        {"window_s", window_s},
        {"within_window_pct", total ? 100.0 * static_cast<double>(within) / static_cast<double>(total) : 0.0},
        {"false_detections", detected - within},
        {"false_detections_note", "fired more than window_s away from the labelled end"},
        {"error_ms", to_json(compute_stats(err), 1000.0)},
        {"per_group_error_ms", per_group}}},
      {"progress", {{"error_pct", to_json(compute_stats(perr), 100.0)}, {"per_group_error_pct", per_sync}}},
      {"update", {{"frames", frames}, {"us_per_frame", frames ? 1e6 * secs / static_cast<double>(frames) : 0.0}}},
  };
}

}  // namespace hrc::collaboration
