#include "core/tracking_dropouts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace hrc::collaboration {

Status validate(const DropoutConfig& cfg) {
  if (!(cfg.fraction >= 0.0) || cfg.fraction > 0.5)
    return make_error(ErrorCode::InvalidArgument, "dropout fraction must be in [0, 0.5], got " + std::to_string(cfg.fraction));
  if (!(cfg.min_s > 0.0) || !(cfg.max_s >= cfg.min_s) || cfg.max_s > 10.0)
    return make_error(ErrorCode::InvalidArgument, "dropout lengths need 0 < min_s <= max_s <= 10 s");
  return {};
}

Result<std::size_t> inject_dropouts(MotionClip& clip, const DropoutConfig& cfg) {
  if (auto st = validate(cfg); !st) return st.error();
  if (cfg.fraction == 0.0 || clip.size() < 3) return std::size_t{0};
  // Bursts start at tracked frames with probability q: a tracked run lasts 1 / q frames on
  // average and a burst L frames, so the lost share is L q / (1 + L q) = fraction.
  const double mean_frames = 0.5 * (cfg.min_s + cfg.max_s) * clip.rate_hz;
  const double q = cfg.fraction / ((1.0 - cfg.fraction) * mean_frames);
  std::mt19937_64 rng(cfg.seed);
  std::bernoulli_distribution start(std::min(1.0, q));
  std::uniform_real_distribution<double> length(cfg.min_s, cfg.max_s);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t lost = 0;
  for (std::size_t i = 1; i + 1 < clip.size(); ++i) {
    if (!start(rng)) continue;
    const double end_t = clip.frames[i].t + length(rng);
    for (; i + 1 < clip.size() && clip.frames[i].t < end_t; ++i, ++lost) clip.frames[i].v.setConstant(nan);
  }
  return lost;
}

std::size_t fill_untracked(MotionClip& clip, GapPolicy policy) {
  auto& fr = clip.frames;
  const auto first = std::find_if(fr.begin(), fr.end(), [](const MotionFrame& f) { return is_tracked(f); });
  if (policy == GapPolicy::Raw || first == fr.end()) return 0;
  std::size_t filled = 0;
  std::size_t prev = static_cast<std::size_t>(first - fr.begin());  // last tracked frame so far
  for (std::size_t i = 0; i < prev; ++i, ++filled) fr[i].v = fr[prev].v;
  for (std::size_t i = prev + 1; i < fr.size();) {
    if (is_tracked(fr[i])) { prev = i++; continue; }
    std::size_t next = i;
    while (next < fr.size() && !is_tracked(fr[next])) ++next;
    for (; i < next; ++i, ++filled) {
      if (policy == GapPolicy::Hold || next == fr.size()) { fr[i].v = fr[prev].v; continue; }
      const double w = (fr[i].t - fr[prev].t) / (fr[next].t - fr[prev].t);
      fr[i].v = (1.0 - w) * fr[prev].v + w * fr[next].v;
    }
  }
  return filled;
}

}  // namespace hrc::collaboration
