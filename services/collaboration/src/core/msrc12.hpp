#pragma once
/// @file msrc12.hpp
/// MSRC-12 head+hands (real Kinect, 30 Hz) loader and the trigger/progress protocol on it.
///
/// Protocol (see README): for each person and gesture with two sequences A and B, author a
/// Trigger group from repetition k of A, ending at its action point and starting a fraction f of
/// the preceding action-point interval earlier; act with all of B (the detector re-arms after each
/// firing). A detection within window_s of an action point of B matches it (one-to-one, nearest
/// first); other detections are false detections. Progress: author the cycle between action
/// points k and k+1 of A as a Synchronize group and estimate it over every cycle of B, starting
/// the estimator at the cycle's first action point; actual progress is linear in time.

#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/feature_map.hpp"
#include "core/msrc12_candidates.hpp"
#include "core/progress_estimator.hpp"
#include "core/trigger_detector.hpp"

namespace hrc::collaboration {

struct Msrc12Sequence {
  std::string id;
  int gesture{0};
  std::string person;
  MotionClip clip;                    ///< untracked all-zero rows removed; t in s from file start
  std::vector<double> action_points;  ///< seconds, same clock as clip
};

/// Loads sequences.csv, action_points.csv and sequences/<id>.csv. progress(i, n) is called per file.
Result<std::vector<Msrc12Sequence>> load_msrc12(const std::filesystem::path& dir,
                                                const std::function<void(std::size_t, std::size_t)>& progress = {});

struct Msrc12Library;  // msrc12_library.hpp

struct Msrc12Protocol {
  TriggerConfig trigger;
  ProgressConfig progress;
  double template_fraction{0.6};  ///< f: template length as a fraction of the previous AP interval, (0, 1]
  /// Anticipation: each trigger template ends this many seconds before its action point, so the
  /// detector fires about that much earlier (its confirmation wait is taken out of the latency).
  double template_lead_s{0.0};  ///< [0, 0.5]
  /// > 0: each trigger template whose motion follows a rest gets its motion part as an extra
  /// template. Going back from its end, past a pose held there and past the motion, the first
  /// still stretch (template_still_keep_s of frames within this share of the template's extent of
  /// one another) is the rest before the gesture; the extra template starts with that stretch. A
  /// slow user rests most of a cycle; a later, faster repetition with a shorter rest cannot match
  /// the whole template within the slope constraint, but can match its motion.
  double template_still_share{0.0};  ///< [0, 0.5]
  double template_still_keep_s{1.0};  ///< [0, 2]
  /// Each authored repetition in a plane of its own (its own Algorithm-1 PCA) instead of one PCA
  /// fitted on all of them; library templates stay in the joint plane. Not with teach_misses.
  bool template_planes{false};
  /// > 0 (with a library): the group's plane from a blend of the authored repetitions' covariance
  /// and the library's other persons' performances of the gesture (gesture_prior), this weight on
  /// the latter (pca_project_joint_prior). (0, 1], 0 = off.
  double plane_prior_weight{0.0};
  std::size_t author_rep{1};      ///< k: which action point of A is authored (>= 1)
  /// Number of authored repetitions k, k+1, ... of A used as trigger templates (>= 1; fewer if A
  /// has fewer). One PCA is fitted on all of them; the detector takes the best-matching one.
  std::size_t templates{1};
  double window_s{1.0};           ///< a detection within this of an AP matches it
  /// Within: act only after action point max(last authored, within_act_after) (0-based index), so
  /// runs with different numbers of templates can be compared on the same acted repetitions.
  std::size_t within_act_after{0};
  /// > 0: body-centred features: hands relative to the head, head relative to its exponential
  /// moving average with this time constant (s). Online (causal); removes where the person stands.
  double centre_tau_s{0.0};
  /// > 0: the trigger detector (templates and stream, not progress) sees every coordinate minus its
  /// causal exponential moving average with this time constant (s), after body-centring: a slow
  /// drift of posture between the authored and the acted repetitions is removed.
  double trigger_highpass_tau_s{0.0};
  /// Set: the trigger detector (templates and stream, not progress) sees this map of the
  /// body-centred clip (e.g. a learned MotionEmbedding) instead of its positions; the high-pass and
  /// the normalisation below then act on the mapped features.
  std::shared_ptr<const FeatureMap> trigger_map;
  /// With a trigger map: run two detectors per group, one on the positions (with the gesture
  /// library, if on) and one on the mapped features (without), and fire when either fires; a
  /// firing of the mapped detector within fusion_merge_s of a positions firing is the same firing.
  bool trigger_fusion{false};
  /// Per person (the author's): a trigger map used instead of trigger_map, e.g. one that was
  /// trained without that person (cross-fitting, so tuning on the training persons does not see
  /// a representation fitted to their own motion).
  std::map<std::string, std::shared_ptr<const FeatureMap>> trigger_map_by_person;
  /// Per authored sequence (its id; before trigger_map_by_person): a trigger map for that
  /// sequence alone, e.g. an embedding adapted to the user's authored repetitions.
  std::map<std::string, std::shared_ptr<const FeatureMap>> trigger_map_by_sequence;
  double fusion_merge_s{0.5};  ///< (0, 5]
  /// Fusion: the mapped detector's a (and per-gesture a) is this times the positions detector's,
  /// so that a stricter second detector adds only its confident firings. (0, 2]
  double fusion_extra_a_factor{1.0};
  /// Fusion rule: false = either detector fires; true = both must, within fusion_merge_s (the
  /// positions firing is kept), so looser thresholds can trade independent false firings away.
  bool fusion_require_both{false};
  /// > 0: the trigger detector (templates and stream, not progress) sees amplitude-normalised
  /// features (normalised(), after the high-pass if both are on) with this time constant (s): a
  /// person who moves smaller or larger than when authoring is scaled back to one amplitude.
  double trigger_normalise_tau_s{0.0};
  double trigger_normalise_floor_m{0.05};      ///< amplitude below which the gain stops growing (m)
  bool trigger_normalise_centre{false};        ///< also remove the moving mean (the posture offset)
  double trigger_normalise_reference_m{0.15};  ///< output amplitude (m; the data's median RMS deviation)
  /// Per-gesture threshold coefficient (gesture id -> a), chosen on the training persons only
  /// (choose_per_gesture_a); gestures not listed use trigger.a.
  std::map<int, double> a_per_gesture;
  /// Progress: start each acted cycle's tracker (ProgressConfig::smoothing > 0) at
  /// (authored cycle / U)^w instead of the authored tempo (w = 0, the default), U the mean of the
  /// user's last progress_user_cycles acted cycles (AP_j - AP_{j-1}, those within 0.5-2x the
  /// authored cycle), clamped to [0.5, 2]; the first acted cycle keeps the authored tempo. [0, 1]
  double progress_user_tempo{0.0};
  std::size_t progress_user_cycles{1};  ///< >= 1
  /// Gesture library (beyond the paper; msrc12_library.hpp): other persons' authored repetitions
  /// of the same gesture, offered as extra trigger templates. Off unless set and
  /// library_templates > 0; the author's own person is never used.
  std::shared_ptr<const Msrc12Library> library;
  std::size_t library_templates{0};  ///< at most this many other persons' repetitions per group
  double library_eps_factor{0.8};    ///< eps (and end gate) of a library template = this x the rule's
  /// The user's other sessions (beyond the paper; nearest_own_curves): repetitions the author's
  /// person authored of the same gesture in other sequences (not the acted one), offered as extra
  /// templates, as a user would author a gesture once and keep its examples. Off unless set and
  /// own_templates > 0.
  std::shared_ptr<const Msrc12Library> own_library;
  std::size_t own_templates{0};  ///< at most this many of the person's other repetitions per group
  double own_eps_factor{1.0};    ///< eps (and end gate) of such a template = this x the rule's
  /// Competing gestures (beyond the paper): the user's own authored repetitions of every other
  /// gesture (never from the acted or the author sequence) run beside the group, one detector per
  /// gesture, as the other Trigger groups of a task would. A firing of the group is vetoed when one
  /// of them scored below rival_ratio x the firing's score between rival_window_s before the match
  /// end and the firing. Off unless set and rival_ratio > 0.
  std::shared_ptr<const Msrc12Library> rivals;
  double rival_ratio{0.0};     ///< [0, 10]
  double rival_window_s{0.5};  ///< [0, 5]
  /// Self-calibrated threshold (beyond the paper; needs >= 2 templates): a is multiplied by
  /// clamp(s / self_target, 1 / self_cap, self_cap), s = msrc12_self_score of the authored
  /// repetitions, so the threshold is set where a held-out authored repetition scores
  /// self_target: looser for a user whose repetitions differ among themselves, stricter for a
  /// consistent one. 0 = off (default), else (0, 1].
  double self_target{0.0};
  double self_cap{1.5};  ///< [1, 4]
  /// Trigger projection (pca_project_joint's consistency w): 0 = PCA of the authored repetitions
  /// (default); (0, 1] weighs directions by how consistently the user repeated the gesture.
  double projection_consistency{0.0};
  /// Teaching from a miss (beyond the paper; CollaborationModel::teach_missed): when an action
  /// point passes by window_s without a firing within window_s of it, the user says so (at AP +
  /// window_s). The best match of the templates ending within the last kTeachSearchSeconds
  /// (locate_performance) becomes a further authored repetition if it scores above
  /// kTeachMinScore: the projection is refitted on all of them and the detector re-armed; otherwise
  /// nothing changes. The missed AP still counts as missed; the correction is not a firing
  /// (Msrc12PairResult::taught). Off by default.
  bool teach_misses{false};
};

/// The trigger detector's features of a (body-centred) clip: the trigger map, the high-pass and the amplitude
/// normalisation of the protocol, if on (identity otherwise).
Result<MotionClip> msrc12_trigger_features(const MotionClip& clip, const Msrc12Protocol& protocol);
struct Msrc12TemplateRange {
  std::size_t begin, end;  ///< frames [begin, end) of the clip
  std::size_t rep;         ///< j: the repetition ends at action point j
  /// With template_still_share > 0: the first frame of its motion (after the rest before it);
  /// begin when there is no such rest.
  std::size_t motion_begin{0};
};
/// Frame ranges of the trigger templates of a clip with action points ap: repetitions
/// author_rep .. author_rep + templates - 1, repetition j from AP_j - template_fraction
/// (AP_j - AP_{j-1}) to AP_j - template_lead_s (too short ones skipped), each with the start of its
/// motion when template_still_share > 0.
std::vector<Msrc12TemplateRange> msrc12_template_ranges(const MotionClip& clip, const std::vector<double>& ap,
                                                        const Msrc12Protocol& protocol);

/// How well the authored repetitions match one another: for each template range k, a detector
/// (cfg without expected-time, relative, adaptive or verifying acceptance) built from the other
/// ranges' curves runs over range k with a third of its length before it and a fifth after; s_k
/// is its lowest score within a fifth of the range's length of the range's end. Returns the median
/// of the s_k (the upper middle one), or NaN with fewer than 2 ranges. Curves are ranges projected
/// with projection, in order.
double msrc12_self_score(const MotionClip& clip, const std::vector<Msrc12TemplateRange>& ranges,
                         const PcaProjection& projection, const std::vector<std::vector<Vec2>>& curves,
                         const TriggerConfig& cfg);

/// The authored part of a sequence: its frames and action points up to the last authored action
/// point (author_rep + templates - 1; within, at least within_act_after), the repetitions a
/// user has performed before acting. Empty action points if the sequence has fewer.
Msrc12Sequence msrc12_authored_part(const Msrc12Sequence& seq, const Msrc12Protocol& protocol, bool within);

/// Causal body-centring of a clip (see Msrc12Protocol::centre_tau_s).
MotionClip body_centred(const MotionClip& clip, double tau_s);
/// Causal high-pass of a clip: each frame minus the exponential moving average (time constant
/// tau_s, started at the first frame) of all 9 coordinates up to and including it.
MotionClip highpassed(const MotionClip& clip, double tau_s);
/// Causal amplitude normalisation of a clip. Per frame, with EMAs of time constant tau_s started
/// at the first frame: m = moving mean of each coordinate, d = x - m, s = sqrt(moving mean of
/// |d|^2 / 9) (one amplitude for all 9 coordinates, so the shape of the motion is kept; s starts
/// at reference_m, i.e. gain 1), gain = reference_m / max(s, floor_m) (the floor caps the gain on
/// still stretches). Output: m + gain x d, or gain x d if centre (the posture offset removed too).
/// Errors (InvalidArgument) for tau_s, floor_m or reference_m not > 0.
Result<MotionClip> normalised(const MotionClip& clip, double tau_s, double floor_m, bool centre, double reference_m);

struct Msrc12PairResult {
  std::string author, act;
  int gesture{0};
  std::string person;
  std::size_t action_points{0}, matched{0}, false_detections{0};
  std::vector<double> errors_s;         ///< |detection - AP| of matched detections
  std::vector<double> detections;       ///< firing times (s, act clock)
  std::vector<double> detection_scores; ///< Detection::score of each firing, same order
  std::vector<double> detection_off_plane; ///< Detection::off_plane of each firing (NaN: gate off)
  std::size_t rival_vetoes{0};          ///< firings vetoed by a competing gesture (rival_ratio)
  std::size_t spatial_vetoes{0};        ///< candidate matches the 9-D check rejected (trigger.spatial_check)
  double spatial_reference{0.0};        ///< that check's reference distance (0 when off)
  std::size_t rival_gestures{0};        ///< competing gestures run beside the group
  double plane_reference{0.0};          ///< the authored repetitions' out-of-plane share (gate on)
  /// Diagnostics of each action point that no firing matched: its time, the lowest detector
  /// score min_k d_k / eps_k within window_s of it (< 1: below threshold, but gated, not a local
  /// minimum long enough, or the detector re-armed), and the signed offset of the nearest firing
  /// (firing - AP; NaN if none).
  std::vector<double> missed_aps, missed_min_score, missed_nearest_firing_s;
  /// Per missed AP: frames within window_s where the best below-threshold template was rejected
  /// by the end gate / as too short / as too long (TriggerDetector::last_gate()).
  std::vector<int> missed_gate_tail, missed_gate_short, missed_gate_long;
  /// Firings that matched no action point, and the signed offset to the nearest AP.
  std::vector<double> false_firings, false_nearest_ap_s;
  /// The paper's counting (GhostAR counts a trigger detected if the model fired for it at all, and
  /// reports separately how many were within 1 s): AP j is detected if some firing falls in its
  /// interval (midway from AP_{j-1} to midway to AP_{j+1}; half the neighbouring interval beyond the
  /// first and last AP); the error is that of the first firing in it.
  std::size_t interval_detected{0};
  std::vector<double> interval_errors_s;
  /// Firings made by the second-chance verification (TriggerConfig::verify_max_score).
  std::vector<double> verified_firings;
  /// Teaching from a miss (Msrc12Protocol::teach_misses): when each correction was made (s).
  std::vector<double> taught;
  /// Per correction: the located performance's score (cost per sample / the threshold per sample;
  /// 0 if none was found) and whether it was learnt (score > kTeachMinScore).
  std::vector<double> taught_scores;
  std::vector<bool> taught_stored;
  std::vector<double> progress_errors;  ///< |est - actual| fractions, 100 per cycle
  std::vector<double> progress_signed;  ///< est - actual, same order (bias per actual progress)
  /// Reference, not a model output: |min(1, elapsed / authored cycle duration) - actual|, i.e. a
  /// clock that assumes the author's tempo. Shows how much of the error DTW removes (or adds).
  std::vector<double> progress_clock_errors;
  /// Reference, same: a clock at the user's previous acted cycle, |min(1, elapsed / (AP_j -
  /// AP_{j-1})) - actual| (the authored cycle for the first acted cycle).
  std::vector<double> progress_last_cycle_clock_errors;
  std::size_t frames{0};
  double update_seconds{0};
  /// Self-calibrated threshold (Msrc12Protocol::self_target): msrc12_self_score and the factor
  /// applied to a (NaN and 1 when off).
  double self_score{std::numeric_limits<double>::quiet_NaN()};
  double self_factor{1.0};
  /// Every action point of the acted clip (s), and the detector's sub-threshold candidates
  /// (msrc12_candidates: score in [1, 3), at their frame time + confirm_s, more than window_s from
  /// every firing; diagnostics).
  std::vector<double> action_point_times;
  std::vector<Msrc12Candidate> candidates;
};

/// Matches firings (time order) with action points: one to one, nearest first, within window
/// seconds (matched, errors_s, false_detections, missed_* offsets, false_*), and the paper's
/// counting (interval_detected, interval_errors_s). Replaces those fields of r (missed_aps and
/// missed_nearest_firing_s only; the other missed_* diagnostics are the caller's).
void match_msrc12_detections(const std::vector<double>& detections, const std::vector<double>& action_points,
                             double window, Msrc12PairResult& r);

/// Fusion of two detectors' results on the same pair (Msrc12Protocol::trigger_fusion): base's
/// firings, plus every firing of extra that is more than merge_s from all of base's (require_both:
/// only base's firings with a firing of extra within merge_s), matched again with the action points. Progress, candidates and the per-miss diagnostics come from base (a
/// miss that base did not have gets a NaN score and zero gate counts); update time is the sum.
Msrc12PairResult fuse_msrc12_results(const Msrc12PairResult& base, const Msrc12PairResult& extra, double merge_s,
                                     double window_s, bool require_both = false);

/// Misses that a confident firing explains (diagnostics of the 1 s criterion): the firing nearest
/// to the missed AP lies more than window and at most 2 x window away, matched no AP, and scored
/// at most the median score of the pair's matched firings, i.e. the motion matched the authored
/// repetitions' end as well as where the firings were right, and the annotated AP sits elsewhere
/// in the motion. Each firing explains at most one miss. Uses detections, detection_scores,
/// missed_aps and false_firings; 0 if fewer than 2 firings were matched.
std::size_t msrc12_offset_misses(const Msrc12PairResult& r, double window);

/// Tempo (Msrc12Protocol::progress_user_tempo) at which the progress tracker of acted cycle j
/// (from aps[j] to aps[j + 1]) starts: (authored / U)^weight clamped to [0.5, 2], U the mean of
/// the last `cycles` acted cycles aps[i] - aps[i - 1], i <= j, that lie within 0.5-2x authored.
/// 1 (the authored tempo) if weight is 0 or there is no such cycle yet.
double msrc12_user_tempo(const std::vector<double>& aps, std::size_t j, double authored, double weight,
                         std::size_t cycles);

/// Trigger score used for tuning: % APs matched - false detections per 100 APs - 0.01 x mean error (ms).
double msrc12_trigger_score(std::size_t action_points, std::size_t matched, std::size_t false_detections,
                            double mean_error_ms);

/// Per-gesture choice of a: for each gesture, the candidate a with the best msrc12_trigger_score
/// over the given (training) results, which are keyed by the a they were run with. Ties keep the
/// smaller a. Only what is passed in is used, so passing training pairs keeps the test split unseen.
std::map<int, double> choose_per_gesture_a(const std::map<double, std::vector<Msrc12PairResult>>& results_by_a);

/// Evaluates one ordered (author, act) pair. Fails if author has too few action points.
/// With expected-time acceptance (protocol.trigger.expect_max_score > 0) the period is the mean
/// authored repetition (AP_j - AP_{j-1} over the templates) and the first window opens one period
/// after expect_anchor (act clock; NaN: only after the detector's first firing).
Result<Msrc12PairResult> evaluate_msrc12_pair(const Msrc12Sequence& author, const Msrc12Sequence& act,
                                              const Msrc12Protocol& protocol,
                                              double expect_anchor = std::numeric_limits<double>::quiet_NaN());

/// Within one sequence (the paper's setting: the user acts what they authored, same session):
/// author from the first repetitions of seq as in evaluate_msrc12_pair, then act with the rest of
/// seq, starting after the last authored action point (trigger templates and progress cycle), so
/// no acted frame was seen while authoring, or after action point within_act_after if that is
/// later. Needs at least 2 acted action points. The expected-time anchor is where acting starts.
Result<Msrc12PairResult> evaluate_msrc12_within(const Msrc12Sequence& seq, const Msrc12Protocol& protocol);

}  // namespace hrc::collaboration
