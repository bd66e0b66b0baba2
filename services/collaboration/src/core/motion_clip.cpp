#include "core/motion_clip.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hrc::collaboration {

std::size_t MotionClip::index_at(double t) const {
  if (frames.empty()) return 0;
  auto it = std::lower_bound(frames.begin(), frames.end(), t,
                             [](const MotionFrame& f, double x) { return f.t < x; });
  if (it == frames.end()) return frames.size() - 1;
  auto i = static_cast<std::size_t>(it - frames.begin());
  if (i > 0 && (t - frames[i - 1].t) < (frames[i].t - t)) return i - 1;
  return i;
}

Status validate(const MotionClip& clip) {
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const auto& f = clip.frames[i];
    if (!std::isfinite(f.t) || !f.v.allFinite())
      return make_error(ErrorCode::InvalidArgument, "frame " + std::to_string(i) + " is not finite");
    if (i > 0 && !(f.t > clip.frames[i - 1].t))
      return make_error(ErrorCode::InvalidArgument,
                        "frame " + std::to_string(i) + ": timestamps must be strictly increasing");
  }
  return {};
}

Vec9 sample_at(const MotionClip& clip, double t) {
  const auto& fr = clip.frames;
  if (t <= fr.front().t) return fr.front().v;
  if (t >= fr.back().t) return fr.back().v;
  auto it = std::upper_bound(fr.begin(), fr.end(), t,
                             [](double x, const MotionFrame& f) { return x < f.t; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return (1.0 - w) * a.v + w * b.v;
}

Result<MotionClip> resample(const MotionClip& clip, double rate_hz) {
  if (!(rate_hz > 0.0) || rate_hz > 10000.0)
    return make_error(ErrorCode::InvalidArgument, "rate_hz must be in (0, 10000]");
  if (clip.empty()) return make_error(ErrorCode::EmptyClip, "cannot resample an empty clip");
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {  // as validate(), but untracked frames pass
    const double t = clip.frames[i].t;
    if (!std::isfinite(t)) return make_error(ErrorCode::InvalidArgument, "frame " + std::to_string(i) + ": time is not finite");
    if (i > 0 && !(t > clip.frames[i - 1].t))
      return make_error(ErrorCode::InvalidArgument, "frame " + std::to_string(i) + ": timestamps must be strictly increasing");
  }
  MotionClip out;
  out.rate_hz = rate_hz;
  const double t0 = clip.frames.front().t;
  const auto n = static_cast<std::size_t>(std::floor(clip.duration() * rate_hz + 1e-9)) + 1;
  out.frames.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t0 + static_cast<double>(i) / rate_hz;
    out.frames.push_back({t, sample_at(clip, t)});
  }
  return out;
}

Result<MotionClip> trim(const MotionClip& clip, std::size_t begin, std::size_t end) {
  if (clip.empty()) return make_error(ErrorCode::EmptyClip, "cannot trim an empty clip");
  if (begin >= end || end > clip.size())
    return make_error(ErrorCode::OutOfRange, "trim range [" + std::to_string(begin) + ", " +
                                                 std::to_string(end) + ") outside clip of " +
                                                 std::to_string(clip.size()) + " frames");
  MotionClip out;
  out.rate_hz = clip.rate_hz;
  out.frames.assign(clip.frames.begin() + static_cast<std::ptrdiff_t>(begin),
                    clip.frames.begin() + static_cast<std::ptrdiff_t>(end));
  return out;
}

Result<MotionClip> extend(const MotionClip& clip, const MotionClip& extension, double blend_s) {
  if (clip.empty()) return make_error(ErrorCode::EmptyClip, "cannot extend an empty clip");
  if (extension.empty()) return make_error(ErrorCode::EmptyClip, "extension is empty");
  if (blend_s < 0.0) return make_error(ErrorCode::InvalidArgument, "blend_s must be >= 0");
  auto ext = resample(extension, clip.rate_hz);
  if (!ext) return ext.error();
  MotionClip out = clip;
  const double dt = 1.0 / clip.rate_hz;
  const double shift = clip.frames.back().t + dt - ext->frames.front().t;
  const Vec9 offset = clip.frames.back().v - ext->frames.front().v;
  const double ext_t0 = ext->frames.front().t;
  for (const auto& f : ext->frames) {
    const double since = f.t - ext_t0;
    const double w = blend_s > 0.0 ? std::max(0.0, 1.0 - since / blend_s) : 0.0;
    out.frames.push_back({f.t + shift, f.v + w * offset});
  }
  return out;
}

Eigen::Matrix<double, 9, Eigen::Dynamic> to_matrix(const MotionClip& clip, std::size_t begin,
                                                   std::size_t end) {
  Eigen::Matrix<double, 9, Eigen::Dynamic> m(9, static_cast<Eigen::Index>(end - begin));
  for (std::size_t i = begin; i < end; ++i) m.col(static_cast<Eigen::Index>(i - begin)) = clip.frames[i].v;
  return m;
}

}  // namespace hrc::collaboration
