#include "core/trigger_score_sampler.hpp"

#include <utility>

namespace hrc::collaboration {

std::optional<TriggerScore> TriggerScoreSampler::add(double t, const std::optional<TriggerScore>& score) {
  std::optional<TriggerScore> due;
  if (window_ && (!score || score->group != window_->group)) {  // the group is not awaited any more
    due = std::exchange(window_, std::nullopt);
    window_start_.reset();
  }
  if (!score) return due;
  if (!window_ || score->score < window_->score) window_ = score;
  if (!window_start_) window_start_ = t;
  if (!due && t - *window_start_ >= period_s_ - 1e-9) {
    due = std::exchange(window_, std::nullopt);
    window_start_.reset();
  }
  return due;
}

void TriggerScoreSampler::reset() {
  window_.reset();
  window_start_.reset();
}

}  // namespace hrc::collaboration
