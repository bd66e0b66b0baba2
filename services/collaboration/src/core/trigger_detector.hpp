#pragma once
/// @file trigger_detector.hpp
/// Trigger detection: has the user just finished the group's gesture?
///
/// The paper compares the latest n frames with the group by full DTW at every frame (O(n^2) per
/// frame) and fires at a local minimum of the distance below eps = a * n. We keep the decision rule
/// but compute the distance with SPRING (streaming subsequence DTW, O(n) per frame), which also
/// lets the matched stretch be shorter or longer than n frames (speed changes, pauses).

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "core/dtw.hpp"
#include "core/pca_projection.hpp"
#include "core/score_baseline.hpp"
#include "core/spring.hpp"

namespace hrc::collaboration {

/// How eps scales with the group.
enum class ThresholdMode {
  Absolute,          ///< eps = a * n (paper; a in metres per frame)
  RelativeToSpread,  ///< eps = a * n * spread (a is dimensionless; spread = RMS of the projected group)
};

/// When a candidate minimum is accepted.
enum class ConfirmMode {
  LocalMin,  ///< distance did not improve for confirm_s seconds (paper's local minimum)
  Spring,    ///< SPRING's rule: no live path can still beat the candidate (may wait longer)
};

/// Trigger detection parameters (see README for how they were chosen).
struct TriggerConfig {
  double a{0.8};                                           ///< threshold coefficient, (0, 100]
  ThresholdMode threshold{ThresholdMode::RelativeToSpread};  ///< meaning of a
  ConfirmMode confirm{ConfirmMode::LocalMin};              ///< candidate confirmation rule
  double confirm_s{0.1};   ///< LocalMin: seconds without improvement before firing, [0, 2]
  /// LocalMin: a lower score replaces the candidate (and restarts the wait) only if it is below
  /// (1 - confirm_min_gain) x the candidate's, so noise on a held final pose does not keep
  /// postponing the firing. 0 = any improvement (the paper's local minimum). [0, 0.5]
  double confirm_min_gain{0.0};
  /// LocalMin: a confident candidate waits less. With R > 0 the wait is confirm_s x min(1, score / R):
  /// a match at a fraction of its threshold needs no long proof that it is the minimum. 0 = off
  /// (the full wait for every candidate), else (0, 1].
  double confirm_score_ref{0.0};
  double min_duration_ratio{0.4};  ///< reject matches shorter than this x group duration, [0, 1]
  double max_duration_ratio{3.0};  ///< reject matches longer than this x group duration, >= 1
  /// Slope constraint on the SPRING path: no stretch of the match may be more than this many times
  /// faster than the template (an integer r consumes <= r template samples per frame). 0 = off.
  int max_speedup{0};  ///< 0 or [1, 10]
  /// > 0: the spatial check (set_spatial_check, with the group's performances when it has >= 2):
  /// a match is a candidate only if, in all 9 coordinates, it lies within this factor x the
  /// performances' own nearest-sibling distance of the nearest one. 0 = off; (0, 10].
  double spatial_check{0.0};
  /// End gate: the last tail_fraction of the group must match with a mean local cost below
  /// tail_factor * (eps / n). Stops early firing when only the gesture's end is missing. 0 = off.
  double tail_fraction{0.2};  ///< [0, 1]
  double tail_factor{1.0};    ///< (0, 10]
  /// Velocity (first-difference) features alongside positions: local cost
  /// |x - y| + w (spread / vspread) |dx - dy|, dx = (x_t - x_{t-lag}) * rate / lag of the projected
  /// stream, dy the same on each template, vspread the RMS template velocity (so w is
  /// dimensionless); eps and the end gate are scaled by (1 + w). 0 = off.
  double velocity_weight{0.0};  ///< [0, 10]
  int velocity_lag{1};          ///< frames, [1, 10]
  /// With velocity: the end gate compares the tail's position cost alone with tail_factor x a x
  /// spread (as without velocity) instead of the full cost with (1 + w) x that.
  bool velocity_tail_positions{false};
  /// Extra templates: every authored template is also resampled (linearly) to s x its length for
  /// each s here (s < 1: a faster performance), each with its own eps = a * n_s * spread and
  /// duration. Empty = only the authored templates. Each s in [0.25, 4].
  std::vector<double> time_scales;
  /// Online template adaptation (self-training, no labels): when the detector fires with a score
  /// min_k d_k / eps_k <= adapt_confidence, the matched stretch of the live stream (SPRING match
  /// start .. end, projected with the group's PCA) becomes an extra template with its own
  /// eps = a * n * spread (x (1 + w) with velocity) and duration, so a user whose motion drifts over
  /// a session is followed. At most adapt_max such templates (FIFO: the oldest is replaced); the
  /// authored ones are never replaced. They survive re-arming (reset()); clear_adapted() drops them.
  /// 0 = off (default).
  int adapt_max{0};              ///< [0, 10]
  double adapt_confidence{1.0};  ///< (0, 1]
  /// Adopt only firings of an authored template (not of an adapted one): no chains of adopted
  /// matches, so errors in where a match ends do not compound (but drift is followed one step only).
  bool adapt_authored_only{false};
  /// eps of an adapted template = this x the authored rule's eps for its length, (0, 1].
  double adapt_eps_factor{1.0};
  /// Relative (prominence) acceptance: a candidate minimum with score 1 <= s < relative_max_score
  /// is also accepted when s <= relative_ratio x B, B = the relative_quantile of the detector's
  /// own score over the preceding relative_window_s seconds (ScoreBaseline; kept across re-arms,
  /// used once it holds half a window; the first n frames after a re-arm, n = the shortest
  /// authored template, are left out). The acceptance level T = max(1, min(S_max, rho B)) replaces
  /// 1 for every template, and the end gate's limit is scaled by T too; the duration gates and the
  /// confirmation rule are unchanged. 0 = off (default).
  double relative_ratio{0.0};        ///< rho, [0, 1)
  double relative_max_score{2.0};    ///< S_max, (1, 10]
  double relative_window_s{4.0};     ///< W, [0.5, 60]
  double relative_quantile{0.5};     ///< q, [0.05, 0.95]
  /// A candidate accepted relatively (score >= 1) fires only after max(confirm_s, this) without
  /// improvement, so an earlier, weaker dip of the same repetition (cyclic gestures) can still be
  /// replaced by the better one that follows. [0, 2]
  double relative_confirm_s{0.5};
  /// End gate learned from the authored templates (needs >= 2): template k's end gate limit is
  /// raised to tail_from_templates x the largest tail cost of another authored template matched
  /// against it (how differently the author's own repetitions end), if that is higher. 0 = off.
  double tail_from_templates{0.0};  ///< [0, 10]
  /// Second-chance verification of near misses. A candidate local minimum that is rejected only
  /// because its score min_k d_k / eps_k is in [1, verify_max_score) (the duration gates passed;
  /// SPRING's end gate is not consulted) is checked once, when it has not improved for confirm_s:
  /// the matched stretch (SPRING match start .. the minimum) and each template are normalised by
  /// their own mean and RMS radius (the stretch's radius relative to the template's clamped to
  /// [1/verify_max_gain, verify_max_gain]); it fires if for some template the DTW distance of the
  /// normalised curves / the template length is <= verify_a and, with tail_fraction > 0, the mean
  /// local cost of that path over the template's last tail_fraction is <= tail_factor x verify_a.
  /// The check is made after max(confirm_s, verify_confirm_s) without improvement (a verified
  /// firing re-arms the detector, so it must not pre-empt a better minimum of the same repetition).
  /// A rejected minimum is not checked again; the next one needs a new descent of the score.
  /// 0 = off (default).
  double verify_max_score{0.0};  ///< S: 0 (off) or (1, 10]
  double verify_a{0.5};          ///< mean normalised cost per template sample, (0, 10]
  double verify_max_gain{2.0};   ///< g, [1, 10]
  double verify_confirm_s{0.0};  ///< [0, 2]
  /// Expected-time acceptance (the authored timing as a prior): when the caller has told the
  /// detector when the gesture should end (expect(period, anchor)), a candidate minimum with score
  /// 1 <= s < expect_max_score whose match ends within expect_tolerance x period of anchor + k x
  /// period (k = 1 .. expect_cycles) is accepted too; the end gate's limit is scaled by the same
  /// level, the duration gates are unchanged, and such a candidate waits max(confirm_s,
  /// relative_confirm_s) like a relatively accepted one. Every firing moves the anchor to its match
  /// end. 0 = off (default).
  double expect_max_score{0.0};  ///< S_e: 0 (off) or (1, 10]
  double expect_tolerance{0.15}; ///< half-width of a window as a fraction of the period, (0, 0.5]
  int expect_cycles{2};          ///< windows after the anchor, [1, 10]
  /// Tempo tracking of the expected windows: a firing whose interval I from the anchor lies
  /// within 0.35 of a whole number k of periods moves the period towards I / k with this gain
  /// (P <- (1 - g) P + g I / k, kept within [0.5, 2] x the period given to expect()). 0 = off.
  double expect_tempo_gain{0.0};  ///< g, [0, 1]
  /// Re-arming with overlap: after a firing, a later match may start up to this fraction q of the
  /// fired match's length L before the fired match's end (those frames are replayed into the fresh
  /// SPRING columns) and must end at least q x L after it. A firing early in a repetition then no
  /// longer leaves too little of it for the repetition's true end to match, while the end of the
  /// fired match cannot fire twice. 0 = off (default): later matches start after the firing, the
  /// paper's re-arm. [0, 0.9]
  double rearm_overlap{0.0};
  /// Out-of-plane gate (beyond the paper). Algorithm 1 matches in the group's 2-D PCA plane, so it
  /// cannot see motion across that plane: another gesture whose shadow on the plane resembles the
  /// group matches it. The gate measures the matched stretch's motion in 9-D (the squared
  /// frame-to-frame displacements) and rejects the match when more than this fraction of it lies
  /// outside the plane. With plane_relative (the default), the limit is F above the share of the
  /// authored repetitions themselves (TriggerDetector::set_plane_reference; a group whose gesture
  /// moves across its plane is allowed as much); else F itself. 0 = off, else (0, 1].
  double plane_max_out{0.0};
  bool plane_relative{true};
};

Status validate(const TriggerConfig& cfg);

/// Mean and RMS radius about the mean of a curve (radius 0 for an empty or constant curve).
struct CurveScale {
  Vec2 mean{Vec2::Zero()};
  double radius{0.0};
};
CurveScale curve_scale(const Vec2* c, std::size_t n);
/// (c_i - mean) / radius for the curve's own mean and radius (a radius below 1e-9 counts as 1e-9).
std::vector<Vec2> normalised_curve(const std::vector<Vec2>& c);
/// Result of verify_match(): DTW distance of the normalised curves / template length, and the mean
/// local cost of that path over the template tail (0 without a tail).
struct VerifyCost {
  double cost{kInf};
  double tail{0.0};
};
/// Second-chance check (TriggerConfig::verify_*) of stretch s[0..n) against a template given by its
/// normalised curve and radius: s is centred on its own mean and divided by template_radius x
/// clamp(r_s / template_radius, 1 / max_gain, max_gain), r_s its RMS radius; then two-row DTW.
VerifyCost verify_match(const Vec2* s, std::size_t n, const std::vector<Vec2>& template_unit,
                        double template_radius, double max_gain, double tail_fraction);

/// A fired trigger.
struct Detection {
  double time{0.0};        ///< when the detector fired (stream time)
  double match_end{0.0};   ///< stream time of the best match end (the local minimum)
  double match_start{0.0}; ///< stream time of the best match start
  double distance{0.0};    ///< DTW distance at the minimum
  double score{0.0};       ///< distance / eps of the matching template (< 1 unless accepted at a raised level)
  /// With the out-of-plane gate on: the fraction of the match's 9-D motion outside the group's
  /// plane (TriggerConfig::plane_max_out); NaN when the gate is off.
  double off_plane{std::numeric_limits<double>::quiet_NaN()};
};

/// Share of the motion of `frames` (9 x n, one frame per column: the squared frame-to-frame
/// displacements) that lies outside the plane of `projection` (its rows' span); 0 for no motion.
double off_plane_share(const PcaProjection& projection, const Eigen::Matrix<double, 9, Eigen::Dynamic>& frames);

/// Streaming trigger detector for one group (O(n) per frame and template).
///
/// Beyond the paper: a group may be authored from several repetitions (templates, projected with
/// the same PCA). Each template k keeps its own SPRING column and threshold eps_k; the detector
/// works on the normalised score min_k d_k / eps_k, so it fires at a local minimum below 1 of the
/// best-matching repetition (multi-template DTW, as in template-based gesture recognisers).
class TriggerDetector {
 public:
  TriggerDetector(PcaProjection projection, std::vector<Vec2> curve, TriggerConfig cfg,
                  double rate_hz);
  /// Several templates (at least one, none empty); all use the same projection.
  TriggerDetector(PcaProjection projection, std::vector<std::vector<Vec2>> curves, TriggerConfig cfg,
                  double rate_hz);
  /// Adds a template (projected with this detector's PCA) whose eps and end-gate limit are
  /// eps_factor x the rule's for its length, e.g. another person's performance of the gesture
  /// (MSRC-12 gesture library). It counts as authored (never replaced by adaptation). Call before
  /// the first push; a curve of fewer than 2 samples is ignored.
  void add_template(std::vector<Vec2> curve, double eps_factor);
  /// Adds a template in a plane of its own: curve is a performance projected with `projection`
  /// (e.g. its own PCA), and every frame is projected with it for this template. Its eps and
  /// velocity weight follow that projection's spread (x eps_factor). Counts as authored. Call
  /// before the first push. Adaptation, verification, re-arming with overlap and the out-of-plane
  /// gate see the detector's own projection only.
  void add_template(PcaProjection projection, std::vector<Vec2> curve, double eps_factor);
  /// Out-of-plane gate, relative: the share of the authored repetitions' own motion outside the
  /// plane (off_plane_share of each, the largest), which a match may exceed by plane_max_out.
  void set_plane_reference(double share) { plane_ref_ = std::clamp(share, 0.0, 1.0); }
  /// Spatial check (beyond the paper): a match becomes a candidate only if its stretch, in all 9
  /// coordinates, lies within factor x the reference of the nearest of `performances` (the
  /// authored repetitions, 9-D, unprojected), by length-normalised DTW. The reference is how far
  /// the performances lie from one another: the largest distance of one to its nearest sibling.
  /// Needs >= 2 performances; factor <= 0 turns it off. Call before the first push.
  void set_spatial_check(std::vector<std::vector<Vec9>> performances, double factor);
  /// The same with the performances as 9 x n matrices (one frame per column).
  void set_spatial_check(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& performances, double factor);
  double spatial_reference() const { return spatial_ref_; }
  std::size_t spatial_rejections() const { return spatial_rejections_; }
  double plane_reference() const { return plane_ref_; }
  /// Re-arms: forgets the stream and any candidate (adapted templates are kept).
  void reset();
  /// Drops the adapted templates (TriggerConfig::adapt_max), keeping the authored ones.
  void clear_adapted();
  /// Number of adapted templates currently held (<= adapt_max).
  std::size_t adapted_count() const { return templates_.size() - authored_; }
  /// Expected-time acceptance (TriggerConfig::expect_*): the gesture is expected to end period_s
  /// after anchor_t, and every period_s after that (up to expect_cycles); each firing moves the
  /// anchor to its match end. A NaN anchor opens no window before the first firing; period_s <= 0
  /// (or a non-finite one) turns the prior off. Kept across re-arms.
  void expect(double period_s, double anchor_t = std::numeric_limits<double>::quiet_NaN());
  /// Whether a match ending at stream time t lies in an expected window (false when off).
  bool in_expected_window(double t) const;
  /// The current period of the expected windows (0 when off); moves with expect_tempo_gain.
  double expected_period() const { return expect_period_; }
  /// Feeds one frame; returns a detection when the trigger fires (then the detector re-arms).
  std::optional<Detection> push(double t, const Vec9& v);
  /// eps of the first template.
  double threshold() const { return templates_.front().eps; }
  /// Distance of the best-scoring template after the last push.
  double last_distance() const { return last_d_; }
  /// min_k d_k / eps_k after the last push (< 1: below threshold).
  double last_score() const { return last_score_; }
  /// Frames pushed since construction or the last re-arm (0: last_score() describes no frame).
  std::size_t frames_since_reset() const { return times_.size(); }
  std::size_t template_size() const { return templates_.front().spring.size(); }
  std::size_t template_count() const { return templates_.size(); }
  /// End gate limit of template k (mean tail cost per sample).
  double tail_limit(std::size_t k) const { return templates_[k].tail_limit; }
  /// Acceptance level used at the last push: 1, or with relative acceptance max(1, min(S_max, rho B)).
  double last_acceptance() const { return last_accept_; }
  /// Diagnostics: why the lowest-scoring template below threshold was not admissible at the last
  /// push (None: it was, or no template was below 1).
  enum class Gate { None, Tail, TooShort, TooLong, OffPlane, Spatial };
  Gate last_gate() const { return last_gate_; }
  /// Template that produced the candidate or the last detection.
  std::size_t best_template() const { return cand_template_; }
  /// Second-chance verification: checks made since construction, the lowest-cost template's result
  /// of the last check, and whether the detection returned by the last push came from a check.
  std::size_t verify_count() const { return verify_count_; }
  VerifyCost last_verify() const { return last_verify_; }
  bool last_verified() const { return last_verified_; }

 private:
  struct Template {
    Spring spring;
    double eps, duration, tail_limit;
    std::vector<Vec2> unit;  // verification on: the curve normalised by its mean and radius
    double radius{0.0};      // its RMS radius about the mean
    std::size_t plane{0};    // 0: the detector's projection, j > 0: planes_[j - 1]
  };
  Vec2 stream_velocity(const Vec2& x);
  std::optional<Detection> decide(double t);
  double acceptance_level(double best_score, double t) const;
  Template make_template(std::vector<Vec2> c) const;
  Template make_template(std::vector<Vec2> c, double spread, double vw) const;
  void track_tempo(double match_end);  // moves the anchor (and the period, expect_tempo_gain)
  void adopt(std::int64_t start, std::int64_t end);
  void rearm_with_overlap(std::int64_t start, std::int64_t end);
  void learn_tail_limits(const std::vector<std::vector<Vec2>>& curves);
  void track_plane(const Vec9& v);
  /// Out-of-plane share of the motion of frames [start, end] since the re-arm.
  double off_plane_fraction(std::int64_t start, std::int64_t end) const;
  void track_near_miss(double t, double score, std::size_t k);
  std::optional<Detection> verify_near_miss(double t);

  PcaProjection proj_;
  TriggerConfig cfg_;
  double rate_hz_;
  std::vector<Template> templates_;  // authored (incl. time-scaled) first, then adapted ones
  std::size_t authored_{0};          // templates_[0, authored_) are never replaced
  std::size_t adapt_next_{0};        // FIFO: adapted slot replaced next once adapt_max are held
  double vw_{0.0};                   // velocity weight of the Spring rows (0: off)
  std::vector<Vec2> frames_;         // adaptation, verification or overlap on: projected frames since reset
  std::vector<Vec2> velocities_;     // overlap and velocity on: stream velocity of each frame since reset
  double rearm_until_{-kInf};        // overlap: no match may end before this (stream time)
  Eigen::Matrix<double, 9, 9> plane_{Eigen::Matrix<double, 9, 9>::Zero()};  // projector onto the PCA plane
  std::vector<double> cum_out_, cum_all_;  // out-of-plane gate: prefix sums of squared displacement since reset
  std::optional<Vec9> prev_v_;             // the last tracked frame (kept across re-arms)
  double plane_ref_{0.0};                  // relative gate: the authored repetitions' out-of-plane share
  std::vector<double> times_;  // stream time of each push since reset
  std::vector<Vec2> recent_;   // last velocity_lag projected frames (ring; kept across re-arms)
  std::size_t recent_n_{0};
  struct Plane {  // a template's own projection (add_template with a projection)
    PcaProjection projection;
    std::vector<Vec2> recent;  // as recent_, in this plane
    Vec2 x{Vec2::Zero()}, dx{Vec2::Zero()};  // the current frame in this plane
  };
  std::vector<Plane> planes_;
  std::vector<std::vector<Vec9>> spatial_;  // set_spatial_check: the performances (empty: off)
  double spatial_factor_{0.0}, spatial_ref_{0.0};
  std::size_t spatial_rejections_{0};
  std::vector<Vec9> frames9_;  // spatial check on: the 9-D frames since reset
  bool spatial_ok(std::int64_t start, std::int64_t end) const;
  double last_d_{0.0}, last_score_{0.0};
  ScoreBaseline baseline_;          // relative acceptance: recent scores (kept across re-arms)
  std::size_t baseline_min_{0};     // samples needed before the baseline is used
  std::size_t baseline_skip_{0};    // frames after a re-arm not added (shortest authored template)
  double last_accept_{1.0};
  double expect_period_{0.0};  // expected-time acceptance: 0 = no prior
  double expect_base_period_{0.0};  // the period given to expect() (bounds the tempo tracking)
  double expect_anchor_{std::numeric_limits<double>::quiet_NaN()};
  Gate last_gate_{Gate::None};
  std::optional<Detection> cand_;
  double cand_score_{0.0};
  std::size_t cand_template_{0};
  std::int64_t cand_end_{0};
  std::int64_t cand_start_{0};
  // Second-chance verification: the near-miss local minimum being waited on.
  std::optional<Detection> near_;
  double near_score_{0.0};
  std::size_t near_template_{0};
  std::int64_t near_start_{0}, near_end_{0};
  double prev_near_score_{kInf};  // this frame's best near-miss score, for the next frame
  bool near_blocked_{false};      // a minimum was rejected: wait for the score to fall again
  std::size_t verify_count_{0};
  VerifyCost last_verify_;
  bool last_verified_{false};
};

/// The paper's detector: full DTW of the last n frames against the group at each frame (O(n^2)).
/// Kept as the baseline for the benchmark and for comparisons in the evaluation.
class NaiveTriggerDetector {
 public:
  NaiveTriggerDetector(PcaProjection projection, std::vector<Vec2> curve, TriggerConfig cfg,
                       double rate_hz);
  void reset();
  std::optional<Detection> push(double t, const Vec9& v);
  double last_distance() const { return last_d_; }

 private:
  PcaProjection proj_;
  std::vector<Vec2> curve_;
  TriggerConfig cfg_;
  double eps_;
  std::vector<Vec2> window_;  // ring buffer of the last n projected frames
  std::vector<Vec2> ordered_;
  std::vector<double> row_a_, row_b_;
  std::size_t count_{0};
  double last_d_{0.0};
  std::optional<Detection> cand_;
};

/// Curve resampled linearly (by sample index) to max(2, round(scale x size)) samples; the first and
/// last samples are kept.
std::vector<Vec2> time_scaled(const std::vector<Vec2>& curve, double scale);
/// Velocity of a curve at rate_hz: v_i = (y_i - y_{i-lag}) * rate_hz / lag for i >= lag, and
/// v_i = v_lag for i < lag (all zero if the curve has at most lag samples).
std::vector<Vec2> curve_velocity(const std::vector<Vec2>& curve, double rate_hz, int lag);

/// eps for a group of n frames.
double trigger_threshold(const TriggerConfig& cfg, std::size_t n, double spread);

}  // namespace hrc::collaboration
