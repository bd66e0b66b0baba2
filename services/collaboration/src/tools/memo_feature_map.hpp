#pragma once
/// @file memo_feature_map.hpp
/// A FeatureMap that remembers what it mapped: eval-msrc12 maps the same body-centred clips once
/// per tuning run (hundreds of runs), and a learned map costs far more than the detector.

#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "core/feature_map.hpp"

namespace hrc::collaboration::cli {

class MemoFeatureMap : public FeatureMap {
 public:
  explicit MemoFeatureMap(std::shared_ptr<const FeatureMap> inner) : inner_(std::move(inner)) {}

  /// inner's map of clip; a clip equal to one mapped before (every timestamp and value) is
  /// answered from memory.
  MotionClip apply(const MotionClip& clip) const override {
    const std::uint64_t key = fingerprint(clip);
    std::lock_guard<std::mutex> lock(mu_);
    auto range = memo_.equal_range(key);
    for (auto it = range.first; it != range.second; ++it)
      if (same(it->second.first, clip)) return it->second.second;
    MotionClip out = inner_->apply(clip);
    memo_.emplace(key, std::make_pair(clip, out));
    return out;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return memo_.size();
  }

 private:
  static std::uint64_t fingerprint(const MotionClip& c) {  // FNV-1a over the rate, times and values
    std::uint64_t h = 1469598103934665603ull;
    const auto mix = [&h](double x) {
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof b);
      h = (h ^ b) * 1099511628211ull;
    };
    mix(c.rate_hz);
    for (const auto& f : c.frames) {
      mix(f.t);
      for (int k = 0; k < 9; ++k) mix(f.v[k]);
    }
    return h;
  }
  static bool same(const MotionClip& a, const MotionClip& b) {
    if (a.rate_hz != b.rate_hz || a.frames.size() != b.frames.size()) return false;
    for (std::size_t i = 0; i < a.frames.size(); ++i)
      if (a.frames[i].t != b.frames[i].t || a.frames[i].v != b.frames[i].v) return false;
    return true;
  }

  std::shared_ptr<const FeatureMap> inner_;
  mutable std::mutex mu_;
  mutable std::unordered_multimap<std::uint64_t, std::pair<MotionClip, MotionClip>> memo_;
};

}  // namespace hrc::collaboration::cli
