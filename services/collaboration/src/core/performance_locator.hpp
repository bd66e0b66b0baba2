#pragma once
/// @file performance_locator.hpp
/// Teaching from a miss (beyond the paper): where in the recent stream did the user perform the
/// gesture that the detector missed?
///
/// When a Trigger group's detector misses a repetition, the user says so (a "missed" command,
/// CollaborationModel::teach_missed). The stretch of the recent stream that matches the group best
/// (subsequence DTW, SPRING, on the group's projection) becomes one more example of the group, so
/// the user's way of performing it is recognised next time. On MSRC-12 (within, fold 1, held out,
/// the same parameters) the misses fall from 34 to 31 (97.85 -> 98.04 %), with 38 false detections
/// instead of 36; see services/collaboration/docs/experiments.md, "Teaching from a miss".

#include <cstddef>
#include <optional>
#include <vector>

#include "core/pca_projection.hpp"
#include "core/trigger_detector.hpp"

namespace hrc::collaboration {

/// How far back a "missed" command looks by default: the performance must have ended within this
/// many seconds before the command (the user waited for the robot, then said so).
inline constexpr double kTeachSearchSeconds = 2.0;
/// The longest search a command may ask for (a user who typed the command, or said it late).
inline constexpr double kTeachMaxSearchSeconds = 30.0;

/// A located stretch must move: its RMS radius about its own mean, in the group's projection, at
/// least this x its template's. Otherwise the best match of a search that holds no performance
/// (the user stood still after the gesture, or said "missed" late) is a held pose near one of the
/// template's points, and learning it would make the group fire on standing still.
inline constexpr double kTeachMinExtent = 0.25;

/// Teaching stores a located performance only if it scores above this (its cost per sample over
/// the group's threshold per sample): one the group already matches within its threshold was missed
/// for its timing or a gate, not its shape, and learning it adds nothing. On MSRC-12 such stretches
/// (scores 0.1-0.9) were most of the corrections that made later detections worse.
inline constexpr double kTeachMinScore = 1.0;

/// Held end: the frames at the end of a located stretch that stay within this x its template's RMS
/// radius of the stretch's last frame are a pose held after the performance (DTW maps them to the
/// template's last point at almost no cost). They are cut, down to as many as the template itself
/// holds at its end (a gesture may end in a held pose).
inline constexpr double kTeachHoldRadius = 0.1;

/// A located performance: frames [begin, end) of the searched stream, its DTW distance per
/// template sample against the template it matched best, and its extent relative to that
/// template's (RMS radii about their means in the projection).
struct LocatedPerformance {
  std::size_t begin{0}, end{0};
  double cost{0.0};
  double extent{0.0};
  bool ended_in_search{true};  ///< end > earliest_end (else the user stood still after it since)
};

/// Frames of recent stream teaching searches for a group with these templates: the last
/// search_s seconds, and before that 4 x the longest template (a performance up to 4x slower).
std::size_t teach_history_frames(const std::vector<std::vector<Vec2>>& curves, double rate_hz,
                                 double search_s = kTeachSearchSeconds);

/// A located performance's score against its group: cost per sample / the group's threshold per
/// sample (trigger_threshold(cfg, 1, spread)); learnt only above kTeachMinScore.
double teach_score(double cost, const TriggerConfig& cfg, const PcaProjection& projection);

/// Searches stream[0, size) for the stretch that best matches one of the curves (each a template
/// projected with `projection`; SPRING on positions, distance / template length). A candidate is a
/// match ending at index >= earliest_end; its stretch is the match without the pose held after it
/// (kTeachHoldRadius), which must last at least min_ratio x the template's length and move at least
/// kTeachMinExtent x as widely as it. So the stretch may end before earliest_end: the performance
/// ended earlier and the user stood still since.
/// Paths may be at most max_speedup x faster than the template (the slope constraint of
/// TriggerConfig::max_speedup; 0: ceil(1 / min_ratio), at least 1), so that the best path ending
/// at a frame is not a few frames squeezing the whole template. nullopt if there is none (too
/// short a stream, earliest_end past its end, no curve).
std::optional<LocatedPerformance> locate_performance(const PcaProjection& projection,
                                                     const std::vector<std::vector<Vec2>>& curves,
                                                     const std::vector<Vec9>& stream, std::size_t earliest_end,
                                                     double min_ratio, int max_speedup = 0);

}  // namespace hrc::collaboration
