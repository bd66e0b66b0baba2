/// hrc-collab eval-msrc12: trigger detection and progress on real Kinect data (MSRC-12).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/msrc12.hpp"
#include "core/tracking_dropouts.hpp"
#include "tools/cli_common.hpp"
#include "tools/commands.hpp"
#include "tools/defaults.hpp"
#include "tools/msrc12_fold.hpp"
#include "tools/msrc12_report.hpp"

namespace hrc::collaboration::cli {

int cmd_eval_msrc12(int argc, char** argv) {
  const std::vector<std::string> vf = {"--report", "--png", "--a", "--confirm", "--threshold", "--fraction", "--lead", "--trim-still", "--trim-keep", "--plane-prior", "--spatial-check", "--rep", "--window", "--max-pairs", "--centre-tau", "--templates", "--min-duration", "--progress-exp", "--progress-smooth", "--max-speedup", "--velocity", "--velocity-lag", "--time-scales", "--tail-factor", "--adapt", "--adapt-confidence", "--adapt-eps", "--relative", "--relative-max", "--relative-window", "--relative-quantile", "--relative-confirm", "--trigger-highpass", "--trigger-normalise", "--normalise-floor", "--normalise-centre", "--tail-learned", "--verify", "--verify-a", "--verify-gain", "--verify-confirm", "--expect", "--expect-tolerance", "--expect-cycles", "--expect-tempo", "--library", "--library-eps", "--own", "--own-eps", "--progress-user-tempo", "--progress-user-cycles", "--rearm-overlap", "--confirm-gain", "--confirm-score", "--self-target", "--self-cap", "--act-after", "--consistency", "--embed-epochs", "--embed-window", "--embed-hidden", "--embed-margin", "--embed-seed", "--embed-batches", "--embed-adapt", "--embed-adapt-lr", "--embed-adapt-share", "--embed-max-interval", "--fusion-merge", "--fusion-a", "--plane-max", "--rivals", "--rival-window", "--dropout", "--dropout-min", "--dropout-max", "--gap-policy"};
  auto a = parse_args(argc, argv, 2, vf, {"--json", "--help", "--tune", "--tune-quick", "--tune-tail", "--tune-adapt", "--tune-relative", "--tune-expect", "--tune-library", "--tune-own", "--tune-rearm", "--tune-confirm-gain", "--tune-confirm-score", "--tune-self", "--swap-split", "--two-fold", "--adapt-authored-only", "--velocity-tail-positions", "--spring-confirm", "--no-monotonic", "--within", "--per-gesture-a", "--embed", "--fusion", "--fusion-both", "--tune-fusion", "--teach-misses", "--other-gestures", "--plane-absolute", "--template-planes"});
  if (!a) { std::cerr << "error: " << a.error().message << "\n"; return kExitUsage; }
  if (a->has("--help") || a->positional.size() != 1) {
    (a->has("--help") ? std::cout : std::cerr)
        << "usage: hrc-collab eval-msrc12 <dir> [--json] [--report out.json] [--png out.png] [--tune]\n"
           "  [--within] [--templates K] [--per-gesture-a] [--a X] [--threshold rel|abs] [--confirm S]\n"
           "  [--spring-confirm] [--min-duration R] [--max-speedup R] [--fraction F] [--trim-still F] [--trim-keep S] [--template-planes] [--plane-prior W] [--spatial-check F] [--rep K] [--window S] [--max-pairs N]\n"
           "  [--no-monotonic] [--progress-exp E] [--progress-smooth T] [--progress-user-tempo W [--progress-user-cycles N]]\n"
           "  [--centre-tau S]\n"
           "  --trim-still F: a trigger template whose motion follows a rest also gets its motion as an extra template\n"
           "    (rest: --trim-keep S of frames within F x the template's extent, default 1 s); (0, 0.5], 0 = off\n"
           "  --template-planes: each authored repetition in its own PCA plane, not one fitted on all of them\n"
           "  --plane-prior W: each group's PCA plane from its repetitions' covariance blended with the train\n"
           "    persons' performances of the gesture, weight W on those; [0, 1] (0 = off)\n"
           "  --spatial-check F: a match fires only if, in all 9 coordinates, it lies within F x the authored\n"
           "    repetitions' own nearest-sibling distance of the nearest one; [0, 10] (0 = off)\n"
           "  --progress-smooth T: alpha-beta tracking of the progress, time constant T x the cycle, [0, 2] (0 = off)\n"
           "  --progress-user-tempo W: with T > 0, each acted cycle's tracker starts at (authored cycle / U)^W x\n"
           "    the authored tempo, U the mean of the user's last N acted cycles (--progress-user-cycles, default 1,\n"
           "    [1, 20]); [0, 1] (default 0: the authored tempo); --tune chooses T, W and N on train\n"
           "  [--velocity W] [--velocity-lag L] [--time-scales s1,s2,..] [--adapt M] [--adapt-confidence C] [--tune-adapt]\n"
           "  --adapt M: online template adaptation, up to M fired matches become extra templates (0 = off)\n"
           "  --adapt-confidence C: adopt a fired match only if its score d / eps <= C (default 1)\n"
           "  --adapt-authored-only: adopt only firings of an authored template (no chains)\n"
           "  --adapt-eps F: eps of an adapted template = F x the authored rule's (default 1)\n"
           "  --tune-adapt: with --tune, also choose adaptation on train after per-gesture a: off or M 1-3 x C 0.3 / 0.6 / 1 x authored-only x eps factor 1 / 0.7\n"
           "  [--relative RHO] [--relative-max S] [--relative-window W] [--relative-quantile Q] [--relative-confirm C]\n"
           "  [--tune-relative] [--trigger-highpass T] [--trigger-normalise T [--normalise-floor F] [--normalise-centre 0|1]]\n"
           "  [--tail-learned F] [--verify S [--verify-a A] [--verify-gain G] [--verify-confirm C]]\n"
           "  --verify S: second chance for near misses, 0 = off: a local minimum rejected only because its\n"
           "    score is in [1, S) (duration gates passed) is checked once: the matched stretch and each\n"
           "    template, each centred on its mean and scaled by its RMS radius (stretch / template radius\n"
           "    clamped to [1/G, G]), fire if DTW / template length <= A and the path's mean cost over the\n"
           "    template tail <= --tail-factor x A; S in (1, 10]\n"
           "  --verify-a A: verification limit, (0, 10] (default 0.5)\n"
           "  --verify-gain G: largest amplitude ratio normalised away, [1, 10] (default 2)\n"
           "  --verify-confirm C: the check waits max(--confirm, C) s without improvement, [0, 2] (default 0)\n"
           "  [--expect S [--expect-tolerance D] [--expect-cycles C] [--expect-tempo G]] [--tune-expect] [--lead S] [--swap-split | --two-fold]\n"
           "  [--library M [--library-eps F]] [--tune-library]\n"
           "  --library M: gesture library, 0 = off: each group also gets the M other persons' authored\n"
           "    repetitions of its gesture nearest (DTW) to its own templates, one per person, from the train\n"
           "    persons only (never the author's own person), [0, 10]\n"
           "  --library-eps F: eps and end-gate limit of a library template = F x the rule's, (0, 2] (default 0.8)\n"
           "  --tune-library: with --tune, also choose it on train, last (after per-gesture a, --tune-adapt,\n"
           "    --tune-relative, --tune-expect): off or M 1 / 2 / 4 x F 0.6 / 0.8 / 1\n"
           "  [--own M [--own-eps F]] [--tune-own]\n"
           "  --own M: the user's other sessions, 0 = off: each group also gets the M repetitions of its\n"
           "    gesture that the same person authored in other sequences (never the acted one) nearest (DTW)\n"
           "    to its own templates, [0, 10]\n"
           "  --own-eps F: eps and end-gate limit of such a template = F x the rule's, (0, 2] (default 1)\n"
           "  --tune-own: with --tune, also choose it on train, after --tune-library: off or M 1 / 2 / 3 / 5\n"
           "    x F 0.6 / 0.8 / 1\n"
           "  [--act-after J] (--within: act only after action point J (0-based), or the last authored one if\n"
           "    later, so runs with different --templates act on the same repetitions; [0, 20], default 0)\n"
           "  [--self-target T [--self-cap C]] [--tune-self]\n"
           "  --self-target T: self-calibrated threshold, 0 = off: a is multiplied by clamp(s / T, 1/C, C),\n"
           "    s = the median score of each authored repetition against the others (so a held-out authored\n"
           "    repetition scores T); needs --templates >= 2; T in [0, 1]\n"
           "  --self-cap C: largest factor either way, [1, 4] (default 1.5)\n"
           "  --tune-self: with --tune, also choose it on train right after per-gesture a: off or T 0.3 / 0.4 /\n"
           "    0.5 / 0.6 x C 1.25 / 1.5 / 2\n"
           "  [--consistency W]: trigger projection, 0 = PCA (default); (0, 1]: the axes that maximise the\n"
           "    authored repetitions' variance relative to how they differ from one another (DTW-aligned);\n"
           "    needs --templates >= 2\n"
           "  [--confirm-gain G] [--tune-confirm-gain] [--rearm-overlap Q] [--tune-rearm]\n"
           "  --confirm-gain G: a lower score restarts the confirmation wait only if below (1 - G) x the\n"
           "    candidate's, [0, 0.5] (default 0: any improvement)\n"
           "  --tune-confirm-gain: with --tune, also choose it on train after per-gesture a: off or 0.02 / 0.05 / 0.1\n"
           "  [--confirm-score R] [--tune-confirm-score]: a candidate with score s < R waits only confirm x s / R\n"
           "  (0 = off, [0, 1]); --tune-confirm-score chooses off or 0.3 / 0.5 / 0.8 / 1 on train after the gain\n"
           "  --rearm-overlap Q: after a firing, a later match may start up to Q x the fired match's length\n"
           "    before its end (0 = off: only after the firing), [0, 0.9]\n"
           "  --tune-rearm: with --tune, also choose it on train right after per-gesture a: off or 0.25 / 0.4 / 0.55\n"
           "  --lead S: each trigger template ends S s before its action point, so the detector fires about\n"
           "    that much earlier (anticipation), [0, 0.5] (default 0)\n"
           "  --expect S: expected-time acceptance, 0 = off: also accept a local minimum with score in [1, S)\n"
           "    whose match ends within D x P of anchor + k x P (k = 1..C; P = the mean authored repetition,\n"
           "    anchor = the last firing, at first the last authored action point with --within); the end\n"
           "    gate's limit is scaled the same way and it waits max(--confirm, --relative-confirm); S in (1, 10]\n"
           "  --expect-tolerance D: half-width of a window as a fraction of P, (0, 0.5] (default 0.15)\n"
           "  --expect-cycles C: windows after the anchor, [1, 10] (default 2)\n"
           "  --expect-tempo G: tempo tracking, [0, 1] (default 0 = off): a firing k periods (+-0.35) after\n"
           "    the anchor moves P towards its interval / k with gain G (P stays in [0.5, 2] x the authored P)\n"
           "  --tune-expect: with --tune, also choose it on train after per-gesture a (and --tune-adapt,\n"
           "    --tune-relative): off or S 1.3 / 1.6 / 2 x D 0.1 / 0.2 / 0.3 x C 1 / 3 x G 0 / 0.3 / 0.6\n"
           "  --relative RHO: relative (prominence) acceptance, 0 = off: also accept a local minimum with score\n"
           "    1 <= s < S when s <= RHO x B, B = the Q-quantile of the detector's own score over the last W s\n"
           "    (the end gate's limit is scaled the same way); RHO in [0, 1)\n"
           "  --relative-max S: highest score accepted relatively, (1, 10] (default 2)\n"
           "  --relative-window W: baseline window in seconds, [0.5, 60] (default 4)\n"
           "  --relative-quantile Q: baseline quantile, [0.05, 0.95] (default 0.5, the running median)\n"
           "  --relative-confirm S: a relatively accepted candidate fires after max(--confirm, S) s without\n"
           "    improvement, [0, 2] (default 0.5)\n"
           "  --tune-relative: with --tune, also choose relative acceptance on train after per-gesture a (and\n"
           "    --tune-adapt): off or RHO 0.5-0.8 x Q 0.5 / 0.75 / 0.9 x W 3 / 6 s x relative confirm 0.5 / 0.8 s, S = 2\n"
           "  --velocity W: velocity (first-difference) features alongside positions, weight W (0 = off)\n"
           "  --velocity-tail-positions: with --velocity, the end gate uses the position cost alone\n"
           "  --tail-learned F: end gate limit of each template >= F x the largest tail cost of another authored\n"
           "    template matched against it (0 = off)\n"
           "  --tune-tail: also tune the end gate's limit --tail-factor (1 / 1.5 / 2; default 1)\n"
           "  --tune-quick: smaller grid (max speed-up 2, min duration 0 / 0.6, confirm 0.15 / 0.2 / 0.3)\n"
           "  --time-scales: extra templates resampled to s x length (e.g. 0.5,0.7,1.4)\n"
           "  --trigger-highpass T: the trigger detector sees each feature minus its causal moving average\n"
           "    (time constant T s; templates and stream alike; progress unchanged); 0 = off\n"
           "  --trigger-normalise T: the trigger detector sees amplitude-normalised features: each frame's\n"
           "    deviation from its causal moving mean (time constant T s) x 0.15 m / max(RMS deviation, F)\n"
           "    (templates and stream alike, after --trigger-highpass; progress unchanged); 0 = off\n"
           "  --normalise-floor F: amplitude floor in metres, [0.001, 1] (default 0.05): caps the gain on still stretches\n"
           "  --normalise-centre 0|1: 1 = also remove the moving mean (the posture offset); default 0\n"
           "  --centre-tau S: body-centred features (hands - head, head - EMA(head, S)); 0 = raw\n"
           "  --embed: the trigger detector sees a learned representation of the body-centred motion (an MLP\n"
           "    over the last W frames, trained on the fold's train persons so that the same phase of a gesture\n"
           "    maps to the same point for every person; see src/learned/motion_embedding.hpp). Cross-fitted: the\n"
           "    train persons' pairs (tuning, train figures) use one trained on the other half of the train persons\n"
           "  --embed-epochs N [1, 1000] (30), --embed-batches N [1, 100000] (200), --embed-window W frames [4, 90] (20),\n"
           "  --embed-hidden H [8, 1024] (128), --embed-margin M (0, 10] (2), --embed-seed S [0, 1e9] (1),\n"
           "  --embed-max-interval S (0.2, 30] (4): consecutive action points further apart are a pause, not a\n"
           "    labelled cycle (training and adaptation)\n"
           "  --embed-adapt N [1, 100000]: few-shot adaptation: each authoring sequence gets its own copy of\n"
           "    its person's embedding, trained N more batches on its authored repetitions (their labelled\n"
           "    cycles) with that embedding's training data as replay; --embed-adapt-lr L (0, 1] (3e-4),\n"
           "    --embed-adapt-share S [0, 1] (0.5): share of anchors from the user's repetitions\n"
           "  --fusion: with --embed, two detectors per group, on the positions and on the learned features;\n"
           "    either fires (a firing within --fusion-merge S (0, 5] (0.5) s of the other's is the same one);\n"
           "    --fusion-both: both must fire within S (the positions firing is kept); --fusion-a F (0, 2] (1):\n"
           "    the learned detector's a is F x the positions detector's; --tune-fusion: F from 0.5-0.9 on train\n"
           "  --teach-misses: the user teaches each miss: when an action point passes by the window without a\n"
           "    firing near it, the best match of the last 2 s becomes one more authored repetition if the\n"
           "    group does not already match it (score > 1; the model's teach_missed); the miss still counts.\n"
           "    Tuning runs without it, the final train and test runs with it\n"
           "  --plane-max F: the out-of-plane gate: reject a match when more than F of its 9-D motion lies\n"
           "    outside the group's PCA plane beyond the authored repetitions' own share, [0, 1] (0 = off);\n"
           "    --plane-absolute: beyond F itself\n"
           "  --rivals R [--rival-window S]: competing gestures: the person's own authored repetitions of every\n"
           "    other gesture (another sequence; never the acted one) run beside the group; a firing is vetoed\n"
           "    when one scored below R x its score from S (0.5) s before the match end to the firing. The\n"
           "    parameters are tuned without it; the final train and test runs use it\n"
           "  --other-gestures: also run each held-out detector over the same person's sequences of the\n"
           "    other gestures (no action points: every firing is spurious); the report's\n"
           "    test_other_gestures gives the firings per minute, per gesture and the worst pairs\n"
           "Protocol (cross, default): for each person and gesture with two sequences A, B: author a\n"
           "trigger from repetitions K.. K+templates-1 of A (each ending at its action point, starting F x\n"
           "the previous action-point interval earlier) and act with all of B. --within: author from the\n"
           "first repetitions of a sequence and act with its later ones (the paper's setting). A detection\n"
           "within --window s (default 1) of an action point matches it, others are false detections.\n"
           "Persons are split in two: train (1st, 3rd, ... in sorted order) and test (--swap-split: the other\n"
           "way round, the second fold of a 2-fold check); --tune grid-searches\n"
           "a, confirm, min duration, max speed-up (and with --per-gesture-a one a per gesture, 0.3-1.2) and the progress\n"
           "smoothing and user tempo on train only; figures are reported for both splits.\n"
           "--two-fold runs both folds one after the other (each tuned on its own train half) and reports, as\n"
           "\"test\", the two held-out halves pooled: every person held out once; \"folds\" keeps each fold's report.\n"
           "--dropout F [--dropout-min S=0.1] [--dropout-max S=1] [--gap-policy bridge|hold]: the tracker loses the\n"
           "user for about F of every sequence ([0, 0.5], bursts of S s), and the lost frames are replaced as the\n"
           "live model does (bridge: interpolated across the gap, the default; hold: the last tracked pose).\n";
    return a->has("--help") ? kExitOk : kExitUsage;
  }
  Msrc12Protocol proto = msrc12_defaults();
  struct NumFlag { const char* flag; double* dst; double lo, hi; };
  // Reads each given option into its variable (kept if absent); false after printing the error.
  const auto read_numbers = [&a](std::initializer_list<NumFlag> flags) {
    for (const auto& nf : flags) {
      auto v = number_flag(*a, nf.flag, *nf.dst, nf.lo, nf.hi);
      if (!v) { std::cerr << "error: " << v.error().message << "\n"; return false; }
      *nf.dst = *v;
    }
    return true;
  };
  double rep = static_cast<double>(proto.author_rep);
  double max_pairs = 1e9;
  double templates = static_cast<double>(proto.templates);
  double speedup = static_cast<double>(proto.trigger.max_speedup);
  double vlag = static_cast<double>(proto.trigger.velocity_lag);
  double adapt = static_cast<double>(proto.trigger.adapt_max);
  double expect_cycles = static_cast<double>(proto.trigger.expect_cycles);
  double norm_centre = proto.trigger_normalise_centre ? 1.0 : 0.0;
  double library = static_cast<double>(proto.library_templates);
  double own = static_cast<double>(proto.own_templates);
  double user_cycles = static_cast<double>(proto.progress_user_cycles);
  double act_after = static_cast<double>(proto.within_act_after);
  if (!read_numbers({NumFlag{"--a", &proto.trigger.a, 1e-6, 100}, NumFlag{"--confirm", &proto.trigger.confirm_s, 0, 2},
                    NumFlag{"--fraction", &proto.template_fraction, 0.05, 1}, NumFlag{"--lead", &proto.template_lead_s, 0, 0.5}, NumFlag{"--trim-still", &proto.template_still_share, 0, 0.5}, NumFlag{"--trim-keep", &proto.template_still_keep_s, 0, 2}, NumFlag{"--plane-prior", &proto.plane_prior_weight, 0, 1}, NumFlag{"--spatial-check", &proto.trigger.spatial_check, 0, 10}, NumFlag{"--rep", &rep, 1, 8},
                    NumFlag{"--window", &proto.window_s, 0.05, 5}, NumFlag{"--max-pairs", &max_pairs, 1, 1e9}, NumFlag{"--centre-tau", &proto.centre_tau_s, 0, 600}, NumFlag{"--trigger-highpass", &proto.trigger_highpass_tau_s, 0, 600},
                    NumFlag{"--trigger-normalise", &proto.trigger_normalise_tau_s, 0, 600}, NumFlag{"--normalise-floor", &proto.trigger_normalise_floor_m, 0.001, 1}, NumFlag{"--normalise-centre", &norm_centre, 0, 1}, NumFlag{"--tail-learned", &proto.trigger.tail_from_templates, 0, 10},
                    NumFlag{"--templates", &templates, 1, 20}, NumFlag{"--max-speedup", &speedup, 0, 10},
                    NumFlag{"--velocity", &proto.trigger.velocity_weight, 0, 10}, NumFlag{"--tail-factor", &proto.trigger.tail_factor, 0.01, 10}, NumFlag{"--velocity-lag", &vlag, 1, 10},
                    NumFlag{"--adapt", &adapt, 0, 10}, NumFlag{"--adapt-confidence", &proto.trigger.adapt_confidence, 1e-6, 1},
                    NumFlag{"--adapt-eps", &proto.trigger.adapt_eps_factor, 1e-6, 1},
                    NumFlag{"--relative", &proto.trigger.relative_ratio, 0, 0.999},
                    NumFlag{"--relative-max", &proto.trigger.relative_max_score, 1.001, 10},
                    NumFlag{"--relative-window", &proto.trigger.relative_window_s, 0.5, 60},
                    NumFlag{"--relative-quantile", &proto.trigger.relative_quantile, 0.05, 0.95},
                    NumFlag{"--relative-confirm", &proto.trigger.relative_confirm_s, 0, 2},
                    NumFlag{"--verify", &proto.trigger.verify_max_score, 0, 10},
                    NumFlag{"--verify-a", &proto.trigger.verify_a, 1e-6, 10},
                    NumFlag{"--verify-gain", &proto.trigger.verify_max_gain, 1, 10},
                    NumFlag{"--verify-confirm", &proto.trigger.verify_confirm_s, 0, 2},
                    NumFlag{"--expect", &proto.trigger.expect_max_score, 0, 10},
                    NumFlag{"--expect-tolerance", &proto.trigger.expect_tolerance, 1e-6, 0.5},
                    NumFlag{"--expect-cycles", &expect_cycles, 1, 10},
                    NumFlag{"--expect-tempo", &proto.trigger.expect_tempo_gain, 0, 1},
                    NumFlag{"--progress-user-tempo", &proto.progress_user_tempo, 0, 1}, NumFlag{"--progress-user-cycles", &user_cycles, 1, 20},
                    NumFlag{"--library", &library, 0, 10}, NumFlag{"--library-eps", &proto.library_eps_factor, 1e-6, 2},
                    NumFlag{"--own", &own, 0, 10}, NumFlag{"--own-eps", &proto.own_eps_factor, 1e-6, 2},
                    NumFlag{"--min-duration", &proto.trigger.min_duration_ratio, 0, 1},
                    NumFlag{"--rearm-overlap", &proto.trigger.rearm_overlap, 0, 0.9},
                    NumFlag{"--plane-max", &proto.trigger.plane_max_out, 0, 1},
                    NumFlag{"--rivals", &proto.rival_ratio, 0, 10}, NumFlag{"--rival-window", &proto.rival_window_s, 0, 5},
                    NumFlag{"--confirm-gain", &proto.trigger.confirm_min_gain, 0, 0.5},
                    NumFlag{"--confirm-score", &proto.trigger.confirm_score_ref, 0, 1},
                    NumFlag{"--act-after", &act_after, 0, 20}, NumFlag{"--self-target", &proto.self_target, 0, 1}, NumFlag{"--self-cap", &proto.self_cap, 1, 4}, NumFlag{"--consistency", &proto.projection_consistency, 0, 1},
                    NumFlag{"--progress-exp", &proto.progress.sqrt_exponent, 0, 1},
                    NumFlag{"--progress-smooth", &proto.progress.smoothing, 0, 2}})) return kExitUsage;
  proto.author_rep = static_cast<std::size_t>(rep);
  proto.templates = static_cast<std::size_t>(templates);
  proto.trigger.max_speedup = static_cast<int>(speedup);
  proto.trigger.velocity_lag = static_cast<int>(vlag);
  proto.trigger.adapt_max = static_cast<int>(adapt);
  proto.trigger.expect_cycles = static_cast<int>(expect_cycles);
  proto.library_templates = static_cast<std::size_t>(library);
  proto.own_templates = static_cast<std::size_t>(own);
  proto.progress_user_cycles = static_cast<std::size_t>(user_cycles);
  proto.within_act_after = static_cast<std::size_t>(act_after);
  proto.teach_misses = a->has("--teach-misses");
  proto.template_planes = a->has("--template-planes");
  proto.trigger.plane_relative = !a->has("--plane-absolute");
  std::optional<EmbeddingConfig> embed;
  std::optional<EmbeddingAdaptConfig> embed_adapt;
  if (a->has("--embed")) {
    EmbeddingConfig ec;
    double ep = ec.epochs, win = ec.window, hid = ec.hidden, seed = static_cast<double>(ec.seed), nb = ec.batches;
    if (!read_numbers({NumFlag{"--embed-epochs", &ep, 1, 1000}, NumFlag{"--embed-window", &win, 4, 90}, NumFlag{"--embed-hidden", &hid, 8, 1024},
                      NumFlag{"--embed-margin", &ec.margin, 1e-6, 10}, NumFlag{"--embed-seed", &seed, 0, 1e9}, NumFlag{"--embed-batches", &nb, 1, 100000},
                      NumFlag{"--embed-max-interval", &ec.max_interval_s, 0, 30}})) return kExitUsage;
    if (!(ec.max_interval_s > 0.2)) {
      std::cerr << "error: option --embed-max-interval = '" << *a->get("--embed-max-interval") << "' must be a number in (0.2, 30]\n";
      return kExitUsage;
    }
    ec.epochs = static_cast<int>(ep);
    ec.window = static_cast<int>(win);
    ec.hidden = static_cast<int>(hid);
    ec.batches = static_cast<int>(nb);
    ec.seed = static_cast<std::uint64_t>(seed);
    embed = ec;
    if (a->get("--embed-adapt")) {
      EmbeddingAdaptConfig ac;
      double batches = ac.batches;
      if (!read_numbers({NumFlag{"--embed-adapt", &batches, 1, 100000}, NumFlag{"--embed-adapt-lr", &ac.lr, 0, 1},
                        NumFlag{"--embed-adapt-share", &ac.user_share, 0, 1}})) return kExitUsage;
      if (!(ac.lr > 0.0)) {
        std::cerr << "error: option --embed-adapt-lr = '" << *a->get("--embed-adapt-lr") << "' must be a number in (0, 1]\n";
        return kExitUsage;
      }
      if (batches != std::floor(batches)) {
        std::cerr << "error: option --embed-adapt = '" << *a->get("--embed-adapt") << "' must be a whole number\n";
        return kExitUsage;
      }
      ac.batches = static_cast<int>(batches);
      ac.seed = ec.seed;
      embed_adapt = ac;
    } else {
      for (const char* f : {"--embed-adapt-lr", "--embed-adapt-share"})
        if (a->get(f)) { std::cerr << "error: option " << f << " needs --embed-adapt\n"; return kExitUsage; }
    }
    auto m = number_flag(*a, "--fusion-merge", proto.fusion_merge_s, 1e-6, 5);
    if (!m) { std::cerr << "error: " << m.error().message << "\n"; return kExitUsage; }
    proto.fusion_merge_s = *m;
    auto fa = number_flag(*a, "--fusion-a", proto.fusion_extra_a_factor, 0, 2);
    if (!fa || !(*fa > 0.0)) {
      std::cerr << "error: option --fusion-a = '" << a->get("--fusion-a").value_or("") << "' must be a number in (0, 2]\n";
      return kExitUsage;
    }
    proto.fusion_extra_a_factor = *fa;
    proto.trigger_fusion = a->has("--fusion");
    proto.fusion_require_both = a->has("--fusion-both");
    for (const char* f : {"--fusion-both", "--fusion-a", "--tune-fusion"})
      if ((a->has(f) || a->get(f)) && !proto.trigger_fusion) {
        std::cerr << "error: option " << f << " needs --fusion\n";
        return kExitUsage;
      }
    if (!proto.trigger_fusion && (a->has("--tune-library") || a->get("--library"))) {
      std::cerr << "error: --embed without --fusion cannot use the gesture library (--library, --tune-library): the train\n"
                   "  persons' detectors use cross-fitted representations that the library's repetitions are not in\n";
      return kExitUsage;
    }
  } else {
    for (const char* f : {"--embed-epochs", "--embed-window", "--embed-hidden", "--embed-margin", "--embed-seed", "--embed-batches", "--embed-adapt", "--embed-adapt-lr", "--embed-adapt-share", "--embed-max-interval", "--fusion-merge", "--fusion-a", "--tune-fusion", "--fusion", "--fusion-both"})
      if (a->get(f) || a->has(f)) { std::cerr << "error: option " << f << " needs --embed\n"; return kExitUsage; }
  }
  if (act_after != std::floor(act_after) || (act_after > 0 && !a->has("--within"))) {
    std::cerr << "error: option --act-after = '" << *a->get("--act-after") << "' must be a whole number, with --within\n";
    return kExitUsage;
  }
  if ((proto.self_target > 0.0 || a->has("--tune-self")) && proto.templates < 2) {
    std::cerr << "error: option --self-target / --tune-self needs --templates >= 2 (is " << proto.templates
              << "): the calibration matches each authored repetition against the others\n";
    return kExitUsage;
  }
  if (proto.template_planes && (proto.teach_misses || proto.templates < 2)) {
    std::cerr << "error: option --template-planes needs --templates >= 2 and no --teach-misses (a taught performance "
                 "joins the group's one plane)\n";
    return kExitUsage;
  }
  if (a->get("--trim-keep") && !(proto.template_still_share > 0.0)) {
    std::cerr << "error: option --trim-keep needs --trim-still F > 0 (the rest it measures is within F of the extent)\n";
    return kExitUsage;
  }
  if (proto.projection_consistency > 0.0 && proto.templates < 2) {
    std::cerr << "error: option --consistency needs --templates >= 2 (is " << proto.templates
              << "): it compares the authored repetitions with one another\n";
    return kExitUsage;
  }
  if (norm_centre != 0.0 && norm_centre != 1.0) {
    std::cerr << "error: option --normalise-centre = '" << *a->get("--normalise-centre") << "' must be 0 or 1\n";
    return kExitUsage;
  }
  proto.trigger_normalise_centre = norm_centre == 1.0;
  if (proto.trigger.verify_max_score != 0.0 && !(proto.trigger.verify_max_score > 1.0)) {
    std::cerr << "error: option --verify = '" << *a->get("--verify") << "' must be 0 (off) or in (1, 10]\n";
    return kExitUsage;
  }
  if (proto.trigger.expect_max_score != 0.0 && !(proto.trigger.expect_max_score > 1.0)) {
    std::cerr << "error: option --expect = '" << *a->get("--expect") << "' must be 0 (off) or in (1, 10]\n";
    return kExitUsage;
  }
  if (auto ts = a->get("--time-scales")) {
    std::stringstream ss(*ts);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !(v >= 0.25) || v > 4.0) {
        std::cerr << "error: option --time-scales: '" << cell << "' is not a number in [0.25, 4]\n";
        return kExitUsage;
      }
      proto.trigger.time_scales.push_back(v);
    }
  }
  if (auto th = a->get("--threshold")) {
    if (*th != "rel" && *th != "abs") { std::cerr << "error: option --threshold = '" << *th << "' (allowed: rel, abs)\n"; return kExitUsage; }
    proto.trigger.threshold = *th == "abs" ? ThresholdMode::Absolute : ThresholdMode::RelativeToSpread;
  }
  if (a->has("--spring-confirm")) proto.trigger.confirm = ConfirmMode::Spring;
  if (a->has("--velocity-tail-positions")) proto.trigger.velocity_tail_positions = true;
  if (a->has("--adapt-authored-only")) proto.trigger.adapt_authored_only = true;
  if (a->has("--no-monotonic")) proto.progress.monotonic = false;
  const bool two_fold = a->has("--two-fold");
  if (two_fold && a->has("--swap-split")) {
    std::cerr << "error: --two-fold runs both folds; it cannot be combined with --swap-split\n";
    return kExitUsage;
  }
  const std::filesystem::path dir = a->positional[0];
  if (!std::filesystem::exists(dir / "sequences.csv")) {
    std::cerr << "error: " << (dir / "sequences.csv").string() << " not found (expected the msrc12-head-hands layout)\n";
    return kExitUsage;
  }
  auto dropout = dropout_from(*a);
  if (!dropout) { std::cerr << "error: " << dropout.error().message << "\n"; return kExitUsage; }
  auto gap_policy = gap_policy_from(*a, GapPolicy::Bridge, false);  // no live model offline: no raw
  if (!gap_policy) { std::cerr << "error: " << gap_policy.error().message << "\n"; return kExitUsage; }
  auto seqs = load_msrc12(dir, [](std::size_t i, std::size_t n) {
    if (i % 25 == 0 || i + 1 == n) std::cerr << "\rloading " << (i + 1) << "/" << n << std::flush;
  });
  std::cerr << "\n";
  if (!seqs) { std::cerr << "error: " << seqs.error().message << "\n"; return kExitUsage; }
  nlohmann::json dropout_report;
  if (dropout->fraction > 0.0) {  // tracking loss in every sequence, replaced as the live model does
    std::size_t lost = 0, frames = 0;
    for (std::size_t i = 0; i < seqs->size(); ++i) {
      auto& clip = (*seqs)[i].clip;
      DropoutConfig c = *dropout;
      c.seed = 1 + i;
      lost += inject_dropouts(clip, c).value();
      fill_untracked(clip, *gap_policy);
      frames += clip.size();
    }
    dropout_report = {{"fraction", dropout->fraction}, {"min_s", dropout->min_s}, {"max_s", dropout->max_s},
                      {"gap_policy", *gap_policy == GapPolicy::Hold ? "hold" : "bridge"},
                      {"lost_frames_pct", 100.0 * static_cast<double>(lost) / static_cast<double>(std::max<std::size_t>(frames, 1))}};
    std::cerr << "dropouts: " << dropout_report["lost_frames_pct"].get<double>() << " % of frames untracked\n";
  }
  std::vector<FoldRun> folds;
  for (std::size_t parity : two_fold ? std::vector<std::size_t>{0, 1} : std::vector<std::size_t>{a->has("--swap-split") ? 1u : 0u}) {
    auto f = evaluate_fold(*a, dir, *seqs, proto, parity, max_pairs, embed, embed_adapt);
    if (!f) { std::cerr << "error: " << f.error().message << "\n"; return kExitUsage; }
    if (!dropout_report.is_null()) f->report["dropout"] = dropout_report;
    folds.push_back(std::move(*f));
  }
  const auto fold_text = [](const FoldRun& f) {
    std::ostringstream t;
    t << "eval-msrc12 a=" << f.protocol.trigger.a << " fraction=" << f.protocol.template_fraction << " confirm_s=" << f.protocol.trigger.confirm_s << "\n"
      << "train (" << f.train.size() << " pairs):\n" << describe(f.report["train"])
      << "test (" << f.test.size() << " pairs):\n" << describe(f.report["test"]);
    if (f.report.contains("test_other_gestures")) {
      const auto& o = f.report["test_other_gestures"];
      t << "test, other gestures (" << o["pairs"] << " pairs, " << o["minutes"].get<double>() << " min): "
        << o["firings"] << " spurious firings, " << o["per_minute"].get<double>() << " per min\n";
    }
    return t.str();
  };
  if (!two_fold) return finish_report(*a, folds[0].report, fold_text(folds[0]));
  // Both folds: every person is held out once; the pooled held-out figures are the headline.
  std::vector<Msrc12PairResult> pooled = folds[0].test;
  pooled.insert(pooled.end(), folds[1].test.begin(), folds[1].test.end());
  const double window_s = folds[0].protocol.window_s;
  const bool within = a->has("--within");
  nlohmann::json report{{"command", within ? "eval-msrc12 --two-fold --within" : "eval-msrc12 --two-fold (cross)"}, {"dataset", dir.string()},
                        {"protocol", folds[0].report["protocol"]},
                        {"split", "2-fold over persons: each fold tunes on one half (alternate persons in sorted order) and "
                                  "is scored on the other; \"test\" pools both held-out halves, so every person is held out once"},
                        {"test", summarize_msrc(pooled, window_s)}, {"test_diagnostics", diagnostics(pooled, window_s)},
                        {"test_progress_by_actual_pct", progress_by_actual(pooled)}, {"folds", nlohmann::json::array()}};
  if (!dropout_report.is_null()) report["dropout"] = dropout_report;
  std::vector<double> es;
  for (const auto& r : pooled) for (double e : r.errors_s) es.push_back(1000.0 * e);
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  for (auto& f : folds) {
    f.report.erase("samples");  // pooled once, above
    report["folds"].push_back(f.report);
  }
  std::ostringstream text;
  for (std::size_t i = 0; i < folds.size(); ++i) text << "fold " << (i + 1) << ": " << fold_text(folds[i]);
  text << "both folds, held out (" << pooled.size() << " pairs, every person once):\n" << describe(report["test"]);
  return finish_report(*a, report, text.str());
}

}  // namespace hrc::collaboration::cli

