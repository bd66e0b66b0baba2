#include "core/replay.hpp"

#include <stdexcept>

namespace hrc::mocap {

Replay::Replay(collaboration::MotionClip clip, bool loop) : clip_(std::move(clip)), loop_(loop) {
  if (clip_.frames.size() < 2) throw std::invalid_argument("Replay needs a clip of at least two frames");
  const double t0 = clip_.frames.front().t;
  for (auto& f : clip_.frames) f.t -= t0;  // replay clock starts at the first frame
  const double period = clip_.frames.back().t / static_cast<double>(clip_.frames.size() - 1);
  duration_ = clip_.frames.back().t + period;
}

std::vector<DueFrame> Replay::due(double elapsed_s) {
  std::vector<DueFrame> out;
  const std::uint64_t n = clip_.frames.size();
  while (!finished_) {
    const std::uint64_t pass = next_seq_ / n;
    const auto& f = clip_.frames[next_seq_ % n];
    const double t = static_cast<double>(pass) * duration_ + f.t;
    if (t > elapsed_s + 1e-9) break;  // tolerate rounding of the clip's timestamps
    out.push_back({next_seq_, t, f.v});
    ++next_seq_;
    if (!loop_ && next_seq_ == n) finished_ = true;
  }
  return out;
}

}  // namespace hrc::mocap
