#pragma once
/// @file feature_map.hpp
/// A causal map of a body-centred motion clip to the trigger detector's 9-D features, e.g. a
/// learned embedding (src/learned/motion_embedding.hpp). The core only sees this interface, so it
/// builds without the learning library.

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

class FeatureMap {
 public:
  virtual ~FeatureMap() = default;
  /// Same timestamps as clip; frame i depends only on frames 0..i (causal, so online use gives the
  /// same features as applying it to a recorded clip).
  virtual MotionClip apply(const MotionClip& clip) const = 0;
};

}  // namespace hrc::collaboration
