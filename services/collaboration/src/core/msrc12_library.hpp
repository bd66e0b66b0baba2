#pragma once
/// @file msrc12_library.hpp
/// Gesture library for the MSRC-12 protocol (beyond the paper). GhostAR authors a trigger from the
/// user's own demonstration only; when the user later performs the gesture faster or otherwise
/// differently, those templates stop matching (README "Next"). The library holds the trigger
/// repetitions other persons authored for the same gesture; a group takes the few nearest to its
/// own templates as extra templates, with a stricter eps. The evaluation builds it from training
/// persons only and never offers a person their own repetitions, so held-out persons stay unseen.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/msrc12.hpp"

namespace hrc::collaboration {

struct Msrc12LibraryEntry {
  std::string person;
  int gesture{0};
  std::vector<Vec9> frames;  ///< one authored repetition, in the protocol's trigger features
  std::string sequence;      ///< the sequence it was authored in
};

struct Msrc12Library {
  std::vector<Msrc12LibraryEntry> entries;
  /// gesture_prior memo: (gesture, excluded person) -> covariance (the evaluation is single-threaded).
  mutable std::map<std::pair<int, std::string>, Eigen::Matrix<double, 9, 9>> prior_memo;
};

/// The covariance of the library's repetitions of `gesture` by persons other than exclude_person,
/// each about its own mean (the gesture's shape, not where each person held it): a prior for the
/// plane of a group (pca_project_joint_prior). Zero when there are none.
Eigen::Matrix<double, 9, 9> gesture_prior(const Msrc12Library& library, int gesture, const std::string& exclude_person);

/// The authored trigger repetitions (msrc12_template_ranges) of every sequence, body-centred and
/// in trigger features as evaluate_msrc12_pair makes them. Fails on a feature error.
Result<Msrc12Library> build_msrc12_library(const std::vector<const Msrc12Sequence*>& sequences,
                                           const Msrc12Protocol& protocol);

/// Up to m library repetitions of `gesture`, at most one per person and none of exclude_person,
/// projected with `projection`: per person the repetition with the lowest length-normalised DTW
/// distance min_k DTW(c, own_k) / (|c| + |own_k|) to the group's own templates, then the m
/// persons with the lowest such distance (nearest first).
std::vector<std::vector<Vec2>> nearest_library_curves(const Msrc12Library& library, int gesture,
                                                      const std::string& exclude_person,
                                                      const PcaProjection& projection,
                                                      const std::vector<std::vector<Vec2>>& own, std::size_t m);

/// Up to m repetitions of `gesture` that `person` authored in other sequences (neither `author`
/// nor `act`): the user's own earlier sessions of the gesture. Projected with `projection`, the m
/// with the lowest length-normalised DTW distance to the group's own templates (nearest first).
std::vector<std::vector<Vec2>> nearest_own_curves(const Msrc12Library& library, int gesture, const std::string& person,
                                                  const std::string& author, const std::string& act,
                                                  const PcaProjection& projection,
                                                  const std::vector<std::vector<Vec2>>& own, std::size_t m);

}  // namespace hrc::collaboration
