#pragma once
/// @file take_generator.hpp
/// Synthetic GhostAR user-study takes (Session 1 protocol): six Trigger gestures G1-G6 and two
/// Synchronize segments, with per-user and per-take speed changes, pauses, amplitude changes and
/// tracking noise. Labels are exact (trigger start/end; synchronize phase knots). Seeded.

#include <cstdint>
#include <vector>

#include "core/take_io.hpp"

namespace hrc::collaboration {

/// Generator parameters.
struct GeneratorConfig {
  std::size_t users{12};          ///< [1, 1000]
  std::size_t takes_per_user{4};  ///< the paper records 4 takes per user, [2, 20]
  std::uint64_t seed{1};
  double rate_hz{kDefaultClipRateHz};
  double user_speed_sd{0.15};  ///< log-normal SD of a user's overall tempo
  double take_speed_sd{0.15};  ///< log-normal SD of each segment's speed in a take
  double warp{0.25};           ///< max within-segment tempo warp, [0, 0.9]
  double pause_prob{0.3};      ///< probability of a pause in a rest or synchronize segment
  double gesture_pause_prob{0.1};  ///< probability of a short hesitation inside a gesture
  double pause_min_s{0.3};
  double pause_max_s{1.2};
  double amplitude_sd{0.10};   ///< log-normal SD of per-user gesture amplitude
  double take_amplitude_sd{0.05};
  double noise_m{0.004};       ///< white tracking noise per coordinate (m)
  double drift_m{0.01};        ///< slow tracking drift amplitude (m)
};

Status validate(const GeneratorConfig& cfg);

/// takes[user][k]; names "u03_t1"; labels: G1..G6 (trigger), S1 carry, S2 push (synchronize).
Result<std::vector<std::vector<Take>>> generate_takes(const GeneratorConfig& cfg);

}  // namespace hrc::collaboration
