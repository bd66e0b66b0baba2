#include "hrc/launch/restart_policy.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace hrc::launch {

std::string_view to_string(RestartMode mode) {
  switch (mode) {
    case RestartMode::Never: return "never";
    case RestartMode::OnFailure: return "on-failure";
    case RestartMode::Always: return "always";
  }
  return "?";
}

std::optional<RestartMode> parse_restart_mode(std::string_view text) {
  for (auto m : {RestartMode::Never, RestartMode::OnFailure, RestartMode::Always})
    if (text == to_string(m)) return m;
  return std::nullopt;
}

void RestartTracker::on_start(TimePoint now) { started_ = now; }

bool RestartTracker::wants_restart(const Termination& how) const {
  if (how.requested_stop) return false;
  switch (policy_.mode) {
    case RestartMode::Never: return false;
    case RestartMode::OnFailure: return how.failed();
    case RestartMode::Always: return true;
  }
  return false;
}

Millis RestartTracker::next_delay() {
  // initial * 2^(n-1), capped; computed by doubling to avoid overflow on long streaks.
  Millis d = policy_.backoff_initial;
  for (int i = 1; i < consecutive_ && d < policy_.backoff_max; ++i) d *= 2;
  return std::min(d, policy_.backoff_max);
}

Decision RestartTracker::on_exit(const Termination& how, TimePoint now) {
  if (started_ && now - *started_ > policy_.period) {  // a long healthy run forgives the past
    consecutive_ = 0;
    window_.clear();
  }
  started_.reset();
  if (how.conflict()) {
    if (policy_.mode != RestartMode::Always)
      return {Decision::Action::Done, Millis{0}, 0,
              fmt::format("another process holds its role (exit {}); restarting cannot help while it runs; restart: {}",
                          exit_code::kConflict, to_string(policy_.mode))};
    return {Decision::Action::Standby, policy_.backoff_max, 0,
            fmt::format("another process holds its role (exit {}); standby, restart: always", exit_code::kConflict)};
  }
  if (!wants_restart(how)) {
    std::string why = how.requested_stop ? "stopped by the launcher"
                      : how.failed()     ? "failed; restart: " + std::string(to_string(policy_.mode))
                                         : "exited cleanly; restart: " + std::string(to_string(policy_.mode));
    return {Decision::Action::Done, Millis{0}, 0, why};
  }
  while (!window_.empty() && now - window_.front() >= policy_.period) window_.pop_front();
  if (static_cast<int>(window_.size()) >= policy_.max_restarts) {
    return {Decision::Action::GiveUp, Millis{0}, 0,
            fmt::format("{} restarts within {:g} s (max_restarts {}, period_s {:g})", window_.size(),
                        std::chrono::duration<double>(policy_.period).count(), policy_.max_restarts,
                        std::chrono::duration<double>(policy_.period).count())};
  }
  window_.push_back(now);
  ++consecutive_;
  ++total_;
  return {Decision::Action::Restart, next_delay(), static_cast<int>(window_.size()), {}};
}

}  // namespace hrc::launch
