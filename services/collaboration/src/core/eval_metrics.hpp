#pragma once
/// @file eval_metrics.hpp
/// Evaluation of the collaboration model on labelled takes (GhostAR Session 1 protocol).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/collaboration_model.hpp"
#include "core/take_io.hpp"

namespace hrc::collaboration {

/// Summary statistics of a sample.
struct Stats {
  std::size_t n{0};
  double mean{0}, sd{0}, q80{0}, median{0}, max{0};
};
Stats compute_stats(std::vector<double> x);
double quantile(std::vector<double> x, double q);
nlohmann::json to_json(const Stats& s, double scale = 1.0);

/// One labelled trigger of the acting take.
struct TriggerOutcome {
  std::string group;
  double labelled_end{0};
  std::optional<double> detected;  ///< firing time, if it fired
};

/// Progress errors of one synchronize group at 100 uniformly spaced actual-progress points.
struct ProgressOutcome {
  std::string group;
  std::vector<double> errors;  ///< |estimated - actual|, fraction (0..1)
};

/// Result of authoring from one take and acting with another.
struct PairEval {
  std::string author, act;
  std::vector<TriggerOutcome> triggers;
  std::vector<ProgressOutcome> progress;
  std::size_t frames{0};
  double update_seconds{0};  ///< total time spent in CollaborationModel::push
};

/// Authors a one-robot task from `author` (its labels become the groups) and acts with `act`.
/// Each take in `examples` gives every Trigger group one example (TaskSequence::add_example): the
/// frames of its own group of that name, resampled to the author's rate; the first error (no such
/// trigger group, a length outside the allowed ratio) names the take and the group.
Result<PairEval> evaluate_pair(const Take& author, const Take& act, const ModelConfig& cfg,
                               const std::vector<const Take*>& examples = {});

/// Aggregated report (JSON) over pairs; window_s decides "within" counts and false detections.
nlohmann::json summarize(const std::vector<PairEval>& pairs, double window_s = 1.0);

}  // namespace hrc::collaboration
