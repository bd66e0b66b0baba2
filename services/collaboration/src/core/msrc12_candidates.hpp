#pragma once
/// @file msrc12_candidates.hpp
/// Diagnostics of the MSRC-12 misses: the detector's sub-threshold candidates (local minima of its
/// per-frame score that did not fire) and what accepting all of them would give. It bounds what any
/// further acceptance rule on the score could recover, and at what cost in false detections.

#include <cstddef>
#include <vector>

namespace hrc::collaboration {

struct Msrc12PairResult;

struct Msrc12Candidate {
  double t{0.0};      ///< when it would have fired (s, act clock; see msrc12_candidates)
  double score{0.0};  ///< min_k d_k / eps_k at that frame
};

/// Frames i whose score is the lowest of frames i - half .. i + half (the first of equal ones), with
/// min_score <= score < max_score, and more than window_s from every firing. t and score have one
/// entry per frame (non-finite scores are skipped); t is when a firing there would happen (the
/// evaluation passes frame time + the confirmation wait), and is the candidate's t.
std::vector<Msrc12Candidate> msrc12_candidates(const std::vector<double>& t, const std::vector<double>& score,
                                               const std::vector<double>& firings, double window_s,
                                               double min_score, double max_score, std::size_t half);

struct Msrc12Acceptance {
  std::size_t detected{0}, false_detections{0};
};

/// The pair's firings plus every candidate (time order) with score < max_score as a firing at its t
/// (one within window_s after an earlier added one is dropped), matched one to one with
/// action_points within window_s (match_msrc12_detections).
Msrc12Acceptance msrc12_accept_candidates(const std::vector<double>& firings, const std::vector<Msrc12Candidate>& cands,
                                          const std::vector<double>& action_points, double max_score, double window_s);

}  // namespace hrc::collaboration
