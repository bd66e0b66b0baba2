#pragma once
/// @file defaults.hpp
/// Parameters chosen on training splits (see README "Parameters"); reported on held-out data.

#include "core/collaboration_model.hpp"
#include "core/msrc12.hpp"

namespace hrc::collaboration::cli {

/// GhostAR-protocol takes (90 Hz), tuned on generated users with seed 1001.
inline ModelConfig generated_defaults() {
  ModelConfig c;
  c.trigger.a = 0.8;         // centre of the flat optimum 0.6..1.0 on the training users
  c.trigger.confirm_s = 0.05;
  return c;
}

/// MSRC-12 (30 Hz Kinect), tuned on the training persons (within-sequence protocol, 3 templates;
/// `--tune --per-gesture-a` re-derives these and the per-gesture a from the training split).
inline Msrc12Protocol msrc12_defaults() {
  Msrc12Protocol p;
  p.trigger.a = 0.9;
  p.trigger.confirm_s = 0.3;
  p.trigger.min_duration_ratio = 0.6;
  p.template_fraction = 0.6;
  p.centre_tau_s = 3.0;
  p.templates = 3;
  p.progress.smoothing = 0.8;  // fits linear-in-time truth; costs pause response (README)
  return p;
}

}  // namespace hrc::collaboration::cli
