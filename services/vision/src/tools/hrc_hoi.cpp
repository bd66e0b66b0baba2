// hrc-hoi: train and evaluate the grasped-object classifier (hand keypoints -> object).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "calibration.hpp"
#include "hoi/grasp_calibration.hpp"
#include "hoi/grasp_classifier.hpp"
#include "hoi/grasp_dataset.hpp"
#include "hoi/grasp_stream.hpp"
#include "hrc/ml/cli.hpp"
#include "hrc/ml/plot.hpp"
#include "hrc/ml/report.hpp"
#include "hrc/ml/split.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;
using hrc::ml::CommandLine;

namespace {

constexpr const char* kHelp = R"(hrc-hoi: grasped-object anticipation from 21 MediaPipe hand keypoints

  hrc-hoi train --data <dir> --classes bottle,cube,plier,screwdriver --out <model-dir>
                [--sessions 1,2] [--negatives ball,phone,woodblock] [--arch cnn|mlp] [--epochs N]
                [--transform none|palm|palm2d] [--noise SD] [--features xyz|xyz+dist|xyz+angles|xyz+dist+angles]
                [--ensemble K] [--members arch/transform[/features],...] [--finger F] [--bend DEG] [--depth D] [--rotate3d DEG] [--scale S] [--label-smoothing E]
                [--lr LR] [--weight-decay WD] [--input-norm off|centre|standard] [--norm-prior W0]
                [--min-recall 0.9] [--calib 0.1] [--calib-window N|e<alpha>] [--calib-split random|tail] [--holdout F --report r.json] [--threads N] [--seed S]
  hrc-hoi eval  --model <model-dir> --test <dir> [--sessions 3] [--unknown ball,phone,woodblock]
                [--json] [--report r.json] [--png cm.png] [--vote N|e<alpha>[,...]] [--dump logits.json]
                [--window-mean logits|probs] [--stream-orders K] [--stream-seed S] [--fps F]
  hrc-hoi combine --models <model-dir> <model-dir> ... --out <model-dir>

train keeps a stratified `--calib` fraction of the training frames (plus every frame of the
--negatives objects) to choose per-class logit thresholds maximising precision with recall >=
--min-recall. --calib-window N (1..100, default 1 = single frames as above) calibrates them on the
decision the service makes with hoi.window = N instead: the calibration part is the last --calib
fraction of every training recording (contiguous, in video order; trained on the rest) and the
thresholds are chosen on the mean logits of the last N frames (GraspSmoother, restarted at the start
of each calibration segment and of each --negatives recording); meta.json thresholds_window = N.
--calib-window e<alpha> (0 < alpha <= 1) does the same on the exponential window of hoi.window_alpha
(meta.json thresholds_window_alpha). Not with --holdout. --calib-split tail (the default with N > 1; random, the default with N = 1,
needs N = 1) takes the tail calibration part for single frames too: the same networks as with
--calib-window N, to compare the two calibrations. --holdout F reproduces the paper protocol (random stratified F hold-out of all frames
of the selected sessions) and evaluates it. eval reports arg-max metrics and, with thresholds, a
confusion matrix with a "none" column; frames of --unknown objects must come out as "none".
--png cm.png draws the thresholded (cm.png) and arg-max (cm.argmax.png) confusion matrices and, with
--vote and a stream, cm.windows.png: stream accuracy against switch latency for every window.
--vote N adds the figures of GraspSmoother(N): the mean logits of the last N frames of the same
recording (causal), what the service publishes with hoi.window = N (default 1 = single frames);
a list (--vote 1,5,10,20; each 1..100) evaluates every window on the same logits in one pass; e<alpha>
(e.g. e0.1) is the exponential window of hoi.window_alpha = alpha: every past frame of the recording
weighted alpha (1 - alpha)^age (the service's default, e0.1, is chosen in the README). For each
N it also plays the known-object recordings back to back (--stream-orders K random orders, default
10, seeds --stream-seed S.. (default 1); 0 = no stream) through one window that is never reset, as
the service sees a hand that never leaves the camera: stream accuracy and switch latency = frames
after a change of object until the answer is the new object (mean / median; seconds at --fps F,
default 12.5 = the raw sessions' 250 frames in 20 s of capture). --window-mean probs averages the
softmax over the window instead of the logits (log of the mean softmax, so for an ensemble, whose
logits are log-probabilities, one frame is unchanged and the thresholds keep their meaning).
--ensemble K trains K networks (seeds seed .. seed+K-1) into one model directory (member_<i>.pt);
the model answers log(mean softmax) and the thresholds are calibrated on that. --members
cnn/palm,mlp/palm,cnn/none,... makes one network per entry instead (repeated --ensemble times). Augmentation
before the transform (hand_augment.hpp): --finger (per-finger bone-length range), --bend (max joint bend, degrees), --depth (z-scale
range), --rotate3d (max 3-D rotation, degrees), --scale (isotropic range), --noise (per-coordinate SD).
--input-norm centre|standard (default off) normalises each member's 63 transformed coordinates by
the statistics of the session: in training every session's frames by that session's own mean (and
SD with standard; computed on the un-augmented frames, applied to the augmented ones); the pooled
training statistics are stored as the prior, weighted as --norm-prior W0 frames (default 500). eval
then updates the statistics causally (recordings in the --stream-seed order, starting at the prior,
never reset) and also reports, as a non-causal diagnostic, the accuracy with the whole session's
statistics. Only with xyz features. Tried for issue 4 and not kept (README: "Session input
normalisation"); hrc-vision updates them the same way per hand.
combine joins trained models of the same spec into one ensemble and recalibrates nothing (the
thresholds of the first model are kept; retrain with --ensemble for calibrated ones).
)";

std::vector<int> sessions(const CommandLine& cl, const std::string& def) {
  std::vector<int> s;
  for (const auto& v : hv::split_list(cl.get("sessions", def))) s.push_back(std::stoi(v));
  return s;
}

template <typename T>
std::vector<T> pick(const std::vector<T>& v, const std::vector<std::size_t>& idx) {
  std::vector<T> out;
  for (auto i : idx) out.push_back(v[i]);
  return out;
}

/// "15 frames" or "exponential alpha 0.1 (mean age of a 19-frame box)".
std::string window_text(const hv::GraspWindow& w) {
  if (!w.is_exponential()) return std::to_string(w.frames) + " frame(s)";
  char buf[96];
  std::snprintf(buf, sizeof buf, "exponential alpha %g (mean age of a %.0f-frame box)", w.alpha, 2.0 / w.alpha - 1.0);
  return buf;
}

/// The report's "frames" of a window: the box length (a whole number, as before), or for an
/// exponential window the box length with the same mean age (2 / alpha - 1), so scripts that sort by
/// it keep working.
nlohmann::json report_frames(const hv::GraspWindow& w) {
  return w.is_exponential() ? nlohmann::json(2.0 / w.alpha - 1.0) : nlohmann::json(w.frames);
}

/// Options of the window (--window-mean) and of the back-to-back stream of recordings
/// (--stream-orders/--stream-seed/--fps).
struct StreamOptions {
  std::size_t orders{10};
  std::uint64_t seed{1};
  double fps{12.5};
  hv::GraspWindowMean mean{hv::GraspWindowMean::logits};
};

/// Plays the known-object recordings in `orders` fixed-seed random orders through one GraspSmoother(n)
/// that is never reset, pooled: accuracy and switch latency (frames, seconds at opt.fps).
nlohmann::json stream_report(const hv::GraspClassifier& clf, const std::vector<std::vector<float>>& logits,
                             const std::vector<int>& label, const std::vector<std::string>& seq, const hv::GraspWindow& n,
                             const StreamOptions& opt) {
  std::vector<hv::Recording> known;
  for (const auto& r : hv::split_recordings(seq)) {
    if (label[r.begin] >= 0) known.push_back(r);
  }
  hv::StreamStats total;
  for (std::size_t k = 0; k < opt.orders; ++k) {
    total.add(hv::play_stream(logits, label, known, hv::shuffled_order(known.size(), opt.seed + k), n,
                              clf.net().spec().thresholds, false, opt.mean));
  }
  const auto ratio = [](std::size_t a, std::size_t b) { return b ? double(a) / double(b) : 0.0; };
  const auto latency = [&](const std::vector<double>& v, std::size_t never) {
    double mean = 0.0;
    for (double x : v) mean += x / double(v.size());
    const double med = hv::median(v);
    return nlohmann::json{{"mean_frames", mean}, {"median_frames", med}, {"mean_s", mean / opt.fps},
                          {"median_s", med / opt.fps}, {"answered_switches", v.size()}, {"never", never}};
  };
  return {{"orders", opt.orders}, {"seed", opt.seed}, {"fps", opt.fps}, {"recordings", known.size()},
          {"frames", total.frames}, {"switches", total.switches},
          {"argmax_accuracy", ratio(total.argmax_correct, total.frames)},
          {"thresholded_accuracy", ratio(total.thresholded_correct, total.frames)},
          {"argmax_latency", latency(total.argmax_latency, total.argmax_never)},
          {"thresholded_latency", latency(total.thresholded_latency, total.thresholded_never)}};
}

/// Reports after GraspSmoother (causal mean of the logits over window `n` within the same recording;
/// seq = recording id, frames in recording order), as the service does with hoi.window = n, and the
/// back-to-back stream (stream_report) when opt.orders > 0.
nlohmann::json smoothed(const hv::GraspClassifier& clf, const std::vector<std::vector<float>>& logits,
                        const std::vector<int>& label, const std::vector<std::string>& seq, const hv::GraspWindow& n,
                        const StreamOptions& opt) {
  const auto& classes = clf.net().spec().classes;
  auto with_none = classes;
  with_none.push_back("none");
  hrc::ml::ConfusionMatrix argmax(classes), thresh(with_none);
  const auto means = hv::window_means(logits, seq, n, opt.mean);
  std::size_t known = 0, accepted = 0, accepted_correct = 0, unknown = 0, unknown_rejected = 0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const auto& mean = means[i];
    if (label[i] < 0) {  // a frame of an --unknown object: right if answered "none"
      ++unknown;
      unknown_rejected += clf.decide(mean).object ? 0 : 1;
      continue;
    }
    const auto truth = static_cast<std::size_t>(label[i]);
    const auto probs = hv::softmax(mean);
    argmax.add_probs(truth, probs);
    const auto r = clf.decide(mean);
    thresh.add(truth, r.object ? *r.object : classes.size(), r.confidence, probs[truth]);
    ++known;
    accepted += r.object ? 1 : 0;
    accepted_correct += r.object && *r.object == truth ? 1 : 0;
  }
  const std::string mean_of = opt.mean == hv::GraspWindowMean::probs ? "probs" : "logits";
  auto a = hrc::ml::to_json(argmax.report());
  a["title"] = "mean " + mean_of + " over window " + window_text(n) + " (arg-max)";
  auto t = hrc::ml::to_json(thresh.report());
  t["title"] = "mean " + mean_of + " over window " + window_text(n) + " (thresholds)";
  nlohmann::json j{{"window", n.name()}, {"frames", report_frames(n)}, {"alpha", n.alpha}, {"mean", mean_of},
                   {"argmax", a}, {"thresholded", t},
                   {"known_rejected_fraction", known ? 1.0 - double(accepted) / double(known) : 0.0},
                   {"accepted_accuracy", accepted ? double(accepted_correct) / double(accepted) : 0.0},
                   {"unknown_frames", unknown},
                   {"unknown_rejected_fraction", unknown ? double(unknown_rejected) / double(unknown) : 0.0}};
  if (opt.orders > 0) j["stream"] = stream_report(clf, logits, label, seq, n, opt);
  return j;
}

/// Evaluates frames (label -1 = unknown object) into {argmax, thresholded} JSON reports; with windows
/// (and seq), "votes" = smoothed() for each window length and "vote" = the first of them.
nlohmann::json evaluate(const hv::GraspClassifier& clf, const std::vector<std::vector<float>>& logits,
                        const std::vector<int>& label, const std::string& title,
                        const std::vector<std::string>& seq = {}, const std::vector<hv::GraspWindow>& windows = {},
                        const StreamOptions& opt = {}) {
  const auto& classes = clf.net().spec().classes;
  auto with_none = classes;
  with_none.push_back("none");
  hrc::ml::ConfusionMatrix argmax(classes), thresh(with_none);
  std::size_t known = 0, accepted = 0, accepted_correct = 0, unknown = 0, rejected = 0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const auto probs = hv::softmax(logits[i]);
    const auto r = clf.decide(logits[i]);
    const std::size_t pred = r.object ? *r.object : classes.size();
    const std::size_t truth = label[i] >= 0 ? static_cast<std::size_t>(label[i]) : classes.size();
    if (label[i] >= 0) {
      argmax.add_probs(truth, probs);
      ++known;
      accepted += r.object ? 1 : 0;
      accepted_correct += r.object && *r.object == truth ? 1 : 0;
    } else {
      ++unknown;
      rejected += r.object ? 0 : 1;
    }
    thresh.add(truth, pred, r.confidence, truth < classes.size() ? probs[truth] : 0.0);
  }
  auto a = hrc::ml::to_json(argmax.report());
  a["title"] = title + " (arg-max)";
  auto t = hrc::ml::to_json(thresh.report());
  t["title"] = title + " (thresholds)";
  nlohmann::json extra = nlohmann::json::object(), all = nlohmann::json::array();
  if (seq.size() == logits.size()) {
    for (auto n : windows) all.push_back(smoothed(clf, logits, label, seq, n, opt));
  }
  if (!all.empty()) extra = all.front();
  return {{"argmax", a}, {"thresholded", t}, {"vote", extra}, {"votes", all},
          {"known_frames", known}, {"known_accepted_fraction", known ? double(accepted) / double(known) : 0.0},
          {"known_rejected_fraction", known ? 1.0 - double(accepted) / double(known) : 0.0},
          {"accepted_accuracy", accepted ? double(accepted_correct) / double(accepted) : 0.0},
          {"unknown_frames", unknown}, {"unknown_rejected_fraction", unknown ? double(rejected) / double(unknown) : 0.0},
          {"thresholds", clf.net().spec().thresholds}, {"thresholds_window", clf.net().spec().thresholds_window},
          {"thresholds_window_alpha", clf.net().spec().thresholds_window_alpha}};
}

void print_summary(const nlohmann::json& j) {
  if (j.contains("input_norm")) {
    const auto& n = j["input_norm"];
    const auto& d = n["noncausal_whole_session_stats"];
    std::printf("input normalisation %s (prior weight %g frames): statistics updated causally over the recordings in "
                "order seed %zu, never reset (all figures below); non-causal diagnostic with the whole session's "
                "statistics: arg-max accuracy %.4f",
                n["mode"].get<std::string>().c_str(), n["prior_weight"].get<double>(),
                n["causal_order_seed"].get<std::size_t>(), d["argmax_accuracy"].get<double>());
    for (const auto& v : d["votes"]) {
      std::printf(", window %s %.4f", v["window"].get<std::string>().c_str(), v["argmax_accuracy"].get<double>());
    }
    std::printf("\n");
  }
  const double calib_alpha = j["thresholds_window_alpha"].get<double>();
  std::printf("thresholds calibrated on the mean logits over window %s (thresholds_window%s)\n",
              calib_alpha > 0 ? window_text(hv::GraspWindow::exponential(calib_alpha)).c_str()
                              : window_text(j["thresholds_window"].get<std::size_t>()).c_str(),
              calib_alpha > 0 ? "_alpha" : "");
  std::printf("arg-max: accuracy %.4f  macro F1 %.4f on %zu frames\n", j["argmax"]["accuracy"].get<double>(),
              j["argmax"]["macro"]["f1"].get<double>(), j["known_frames"].get<std::size_t>());
  const auto& t = j["thresholded"];
  std::printf("thresholds: known frames accepted %.3f (rejected %.3f), accuracy of accepted %.4f, accuracy over all "
              "frames %.4f, precision of accepted:",
              j["known_accepted_fraction"].get<double>(), j["known_rejected_fraction"].get<double>(),
              j["accepted_accuracy"].get<double>(), t["accuracy"].get<double>());
  for (const auto& c : t["per_class"]) {
    if (c["name"] != "none") std::printf(" %s %.3f", c["name"].get<std::string>().c_str(), c["precision"].get<double>());
  }
  std::printf("\n");
  for (const auto& v : j.value("votes", nlohmann::json::array())) {
    std::printf("window %s (mean %s over the frames of each recording): arg-max accuracy %.4f  macro F1 "
                "%.4f; thresholds: known frames rejected %.3f, accuracy of accepted %.4f, unknown-object frames "
                "rejected %.3f\n",
                v["window"].get<std::string>().c_str(), v["mean"].get<std::string>().c_str(), v["argmax"]["accuracy"].get<double>(),
                v["argmax"]["macro"]["f1"].get<double>(), v["known_rejected_fraction"].get<double>(),
                v["accepted_accuracy"].get<double>(), v["unknown_rejected_fraction"].get<double>());
    if (!v.contains("stream")) continue;
    const auto& s = v["stream"];
    const auto& la = s["argmax_latency"];
    const auto& lt = s["thresholded_latency"];
    std::printf("  stream (%zu orders of %zu recordings, %zu switches, no reset): arg-max accuracy %.4f, switch "
                "latency mean %.2f / median %.1f frames (%.2f / %.2f s), never %zu; thresholds: accuracy %.4f, "
                "latency mean %.2f / median %.1f frames (%.2f / %.2f s), never %zu\n",
                s["orders"].get<std::size_t>(), s["recordings"].get<std::size_t>(), s["switches"].get<std::size_t>(),
                s["argmax_accuracy"].get<double>(), la["mean_frames"].get<double>(), la["median_frames"].get<double>(),
                la["mean_s"].get<double>(), la["median_s"].get<double>(), la["never"].get<std::size_t>(),
                s["thresholded_accuracy"].get<double>(), lt["mean_frames"].get<double>(),
                lt["median_frames"].get<double>(), lt["mean_s"].get<double>(), lt["median_s"].get<double>(),
                lt["never"].get<std::size_t>());
  }
  if (j["unknown_frames"].get<std::size_t>() > 0) {
    std::printf("unknown-object frames rejected as none: %.3f of %zu\n", j["unknown_rejected_fraction"].get<double>(),
                j["unknown_frames"].get<std::size_t>());
  }
}

void write_outputs(const CommandLine& cl, const nlohmann::json& j) {
  if (cl.has("report")) hrc::ml::write_json(cl.get("report"), j);
  if (cl.has("png")) {
    const fs::path rj = cl.get("png") + ".json";
    hrc::ml::write_json(rj, j["thresholded"]);
    const auto out = hrc::ml::plot_confusion_matrix(rj, cl.get("png"));
    if (!out.written) std::fprintf(stderr, "warning: no PNG written: %s\n", out.message.c_str());
    hrc::ml::write_json(rj, j["argmax"]);
    const auto out2 = hrc::ml::plot_confusion_matrix(rj, fs::path(cl.get("png")).replace_extension(".argmax.png"));
    (void)out2;
    const auto votes = j.value("votes", nlohmann::json::array());
    if (std::any_of(votes.begin(), votes.end(), [](const auto& v) { return v.contains("stream"); })) {
      const fs::path wj = cl.get("png") + ".windows.json";  // stream accuracy vs switch latency per window
      hrc::ml::write_json(wj, {{"votes", votes}, {"argmax", {{"title", j["argmax"].value("title", "")}}}});
      const auto out3 = hrc::ml::plot_with_script("grasp_windows.py", wj, fs::path(cl.get("png")).replace_extension(".windows.png"));
      if (!out3.written) std::fprintf(stderr, "warning: no window PNG written: %s\n", out3.message.c_str());
    }
  }
}

/// A whole number in [lo, hi] given to --key (def when absent); the error names the option and range.
std::size_t whole_option(const CommandLine& cl, const std::string& key, std::size_t def, std::size_t lo, std::size_t hi) {
  if (!cl.has(key)) return def;
  const auto v = cl.get(key);
  const auto range = std::to_string(lo) + ".." + std::to_string(hi);
  if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos || std::stoul(v) < lo ||
      std::stoul(v) > hi) {
    throw std::invalid_argument("--" + key + " '" + v + "': expected a whole number in " + range);
  }
  return std::stoul(v);
}

/// The session number of a GraspSet group "<person>_<session>".
int session_of(const std::string& group) { return std::stoi(group.substr(group.rfind('_') + 1)); }

std::vector<int> sessions_of(const hv::GraspSet& data) {
  std::vector<int> s;
  for (const auto& g : data.group) s.push_back(session_of(g));
  return s;
}

/// Logits of x; a normalising model normalises every frame by the whole statistics of its session,
/// computed on the frames of `ref` of that session (the training normalisation; not causal).
std::vector<std::vector<float>> logits_by_session(const hv::LandmarkNet& net, const std::vector<hv::HandLandmarks>& x,
                                                  const std::vector<int>& session,
                                                  const std::vector<hv::HandLandmarks>& ref,
                                                  const std::vector<int>& ref_session) {
  if (!net.normalises()) return net.logits(x);
  std::vector<std::vector<float>> out(x.size());
  for (int s : std::set<int>(session.begin(), session.end())) {
    std::vector<hv::HandLandmarks> xs, rs;
    std::vector<std::size_t> at;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (session[i] == s) xs.push_back(x[i]), at.push_back(i);
    for (std::size_t i = 0; i < ref.size(); ++i)
      if (ref_session[i] == s) rs.push_back(ref[i]);
    if (rs.empty()) throw std::runtime_error("session " + std::to_string(s) + ": no frames for its input statistics");
    auto state = net.session_state(rs);
    const auto l = net.logits(xs, state, false);
    for (std::size_t k = 0; k < at.size(); ++k) out[at[k]] = l[k];
  }
  return out;
}

/// Logits of a normalising model as the service would compute them: the recordings of the session
/// arrive in one fixed-seed random order (shuffled_order(recordings, seed)), the statistics start at
/// the training prior, are updated with every frame and never reset.
std::vector<std::vector<float>> causal_logits(const hv::LandmarkNet& net, const std::vector<hv::HandLandmarks>& x,
                                              const std::vector<std::string>& seq, std::uint64_t seed) {
  if (!net.normalises()) return net.logits(x);
  const auto recs = hv::split_recordings(seq);
  auto state = net.norm_state();
  std::vector<std::vector<float>> out(x.size());
  for (auto r : hv::shuffled_order(recs.size(), seed)) {
    const std::vector<hv::HandLandmarks> part(x.begin() + static_cast<std::ptrdiff_t>(recs[r].begin),
                                              x.begin() + static_cast<std::ptrdiff_t>(recs[r].end));
    const auto l = net.logits(part, state, true);
    std::copy(l.begin(), l.end(), out.begin() + static_cast<std::ptrdiff_t>(recs[r].begin));
  }
  return out;
}

int train(const CommandLine& cl) {
  const hv::GraspWindow calib_window =
      cl.has("calib-window") ? hv::parse_window(cl.get("calib-window"), "--calib-window", hv::kMaxThresholdsWindow) : hv::GraspWindow(1);
  const bool windowed = calib_window.is_exponential() || calib_window.frames > 1;
  const std::string split = cl.get("calib-split", windowed ? "tail" : "random");
  if (split != "random" && split != "tail") throw std::invalid_argument("--calib-split '" + split + "': expected random or tail");
  if (split == "random" && windowed) {
    throw std::invalid_argument("--calib-split random: the window needs contiguous frames, use tail with --calib-window > 1 or e<alpha>");
  }
  if (split == "tail" && cl.has("holdout")) {
    throw std::invalid_argument("--calib-window / --calib-split tail need whole recordings to calibrate on: not with --holdout");
  }
  hv::LandmarkNetSpec spec;
  spec.format = hv::kGraspModelFormat;
  spec.arch = cl.get("arch", "cnn");
  spec.transform = cl.get("transform", "none");
  spec.features = cl.get("features", "xyz");
  spec.input_norm = hv::parse_input_norm_mode(cl.get("input-norm", "off"), "--input-norm");
  if (cl.has("norm-prior")) {
    if (spec.input_norm == hv::InputNormMode::off) throw std::invalid_argument("--norm-prior needs --input-norm centre or standard");
    const auto v = cl.get("norm-prior");
    char* end = nullptr;
    spec.norm_prior = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(spec.norm_prior >= 0.0) || spec.norm_prior > 1e9) {
      throw std::invalid_argument("--norm-prior '" + v + "': expected a number of frames in 0..1e9");
    }
  }
  spec.classes = hv::split_list(cl.require("classes"));
  const auto negatives = hv::split_list(cl.get("negatives", ""));
  const auto data = hv::load_grasp_dir(cl.require("data"), spec.classes, negatives, sessions(cl, "1,2"));
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = static_cast<int>(cl.number("epochs", 40));
  cfg.seed = static_cast<std::uint64_t>(cl.number("seed", 1));
  cfg.threads = static_cast<int>(cl.number("threads", 2));
  cfg.noise = cl.number("noise", cfg.noise);
  cfg.ensemble = static_cast<int>(cl.number("ensemble", 1));
  cfg.finger = cl.number("finger", 0.0);
  cfg.depth = cl.number("depth", 0.0);
  cfg.bend = cl.number("bend", 0.0);
  cfg.rotate3d_deg = cl.number("rotate3d", 0.0);
  cfg.scale = cl.number("scale", 0.0);
  cfg.label_smoothing = cl.number("label-smoothing", 0.0);
  cfg.lr = cl.number("lr", cfg.lr);
  cfg.weight_decay = cl.number("weight-decay", cfg.weight_decay);
  cfg.verbose = cl.has("verbose");
  std::vector<std::size_t> pos_idx, neg_idx, labels;
  for (std::size_t i = 0; i < data.x.size(); ++i) (data.label[i] >= 0 ? pos_idx : neg_idx).push_back(i);
  for (auto i : pos_idx) labels.push_back(static_cast<std::size_t>(data.label[i]));
  const double holdout = cl.number("holdout", 0.0);
  std::vector<std::size_t> train_idx = pos_idx, test_idx;
  if (holdout > 0) {
    const auto s = hrc::ml::stratified_split(labels, holdout, cfg.seed);
    train_idx = pick(pos_idx, s.train);
    test_idx = pick(pos_idx, s.test);
  }
  std::vector<std::size_t> train_labels;
  for (auto i : train_idx) train_labels.push_back(static_cast<std::size_t>(data.label[i]));
  std::vector<std::string> recording;  // recording id of every frame: one file = object, person, session
  for (std::size_t i = 0; i < data.x.size(); ++i) recording.push_back(data.object[i] + "_" + data.group[i]);
  std::vector<std::size_t> fit, calib;
  if (split == "random") {  // a stratified random fraction of single frames
    const auto cal = hrc::ml::stratified_split(train_labels, cl.number("calib", 0.1), cfg.seed + 1);
    fit = pick(train_idx, cal.train);
    calib = pick(train_idx, cal.test);
  } else {  // the tail of every recording, contiguous for the window
    const auto cal = hv::tail_split(pick(recording, train_idx), cl.number("calib", 0.1));
    fit = pick(train_idx, cal.train);
    calib = pick(train_idx, cal.calib);
    if (calib.empty()) throw std::invalid_argument("--calib-split tail: --calib leaves no calibration frames");
  }
  std::vector<std::size_t> y_fit;
  for (auto i : fit) y_fit.push_back(static_cast<std::size_t>(data.label[i]));
  const auto session = sessions_of(data);
  const auto x_fit = pick(data.x, fit);
  const auto s_fit = pick(session, fit);
  // --members arch/transform[/features],...: one network per entry (repeated --ensemble times),
  // seeds seed, seed+1, ... in that order; otherwise --ensemble networks of --arch/--transform/--features
  std::vector<hv::LandmarkNetSpec> member_specs;
  for (const auto& m : hv::split_list(cl.get("members", ""))) {
    std::vector<std::string> f;
    std::stringstream ss(m);
    for (std::string part; std::getline(ss, part, '/');) f.push_back(part);
    if (f.size() < 2 || f.size() > 3) throw std::invalid_argument("--members entry '" + m + "': expected arch/transform[/features]");
    auto ms = spec;
    ms.arch = f[0];
    ms.transform = f[1];
    ms.features = f.size() == 3 ? f[2] : "xyz";
    member_specs.push_back(ms);
  }
  std::optional<hv::LandmarkNet> trained;
  if (member_specs.empty()) {
    trained.emplace(hv::LandmarkNet::train(spec, x_fit, y_fit, cfg, s_fit));
  } else {
    std::vector<hv::LandmarkNet> parts;
    auto mc = cfg;
    mc.ensemble = 1;
    for (int r = 0; r < cfg.ensemble; ++r) {
      for (const auto& ms : member_specs) {
        parts.push_back(hv::LandmarkNet::train(ms, x_fit, y_fit, mc, s_fit));
        ++mc.seed;
      }
    }
    trained.emplace(parts.size() == 1 ? std::move(parts.front()) : hv::LandmarkNet::combine(std::move(parts)));
  }
  auto net = std::move(*trained);
  spec = net.spec();
  calib.insert(calib.end(), neg_idx.begin(), neg_idx.end());
  // a normalising model: each calibration frame by its training session's statistics, as in training
  auto calib_logits = logits_by_session(net, pick(data.x, calib), pick(session, calib), x_fit, s_fit);
  if (windowed) calib_logits = hv::window_means(calib_logits, pick(recording, calib), calib_window);
  const auto choices = hv::calibrate_thresholds(calib_logits, pick(data.label, calib), spec.classes.size(),
                                                cl.number("min-recall", 0.9));
  net.spec().thresholds = hv::threshold_values(choices);
  net.spec().thresholds_window = calib_window.frames;
  net.spec().thresholds_window_alpha = calib_window.alpha;
  net.spec().extra = {{"train_sessions", sessions(cl, "1,2")}, {"negatives", negatives},
                      {"train_frames", fit.size()}, {"calib_frames", calib.size()}, {"calib_split", split},
                      {"train", {{"members", cl.get("members", "")}, {"epochs", cfg.epochs}, {"seed", cfg.seed}, {"ensemble", cfg.ensemble},
                                 {"noise", cfg.noise}, {"finger", cfg.finger}, {"bend", cfg.bend}, {"depth", cfg.depth},
                                 {"rotate3d", cfg.rotate3d_deg}, {"scale", cfg.scale},
                                 {"label_smoothing", cfg.label_smoothing}, {"lr", cfg.lr},
                                 {"weight_decay", cfg.weight_decay}, {"input_norm", hv::to_string(spec.input_norm)}}}};
  net.save(cl.require("out"));
  std::printf("trained");
  for (std::size_t m = 0; m < net.members(); ++m) std::printf("%s %s", m ? "," : "", net.member_pipeline(m).c_str());
  std::printf(" (%zu parameters) on %zu frames; thresholds (calibrated on %zu frames, window %s):",
              net.parameter_count(), fit.size(), calib.size(), window_text(calib_window).c_str());
  for (std::size_t c = 0; c < choices.size(); ++c) {
    std::printf(" %s %.2f (P %.3f R %.3f)", spec.classes[c].c_str(), choices[c].threshold, choices[c].precision,
                choices[c].recall);
  }
  std::printf("\n");
  if (!test_idx.empty()) {
    const hv::GraspClassifier clf(std::move(net));
    const auto x_test = pick(data.x, test_idx);
    const auto s_test = pick(session, test_idx);
    const auto j = evaluate(clf, logits_by_session(clf.net(), x_test, s_test, x_test, s_test), pick(data.label, test_idx),
                            "hoi random hold-out");
    print_summary(j);
    write_outputs(cl, j);
  }
  return 0;
}

/// The eval window options: --vote N[,N...] (one value) and the stream options.
std::vector<hv::GraspWindow> vote_windows(const CommandLine& cl, StreamOptions& opt) {
  opt.orders = whole_option(cl, "stream-orders", opt.orders, 0, 1000);
  if (cl.has("window-mean")) opt.mean = hv::parse_window_mean(cl.get("window-mean"), "--window-mean");
  opt.seed = whole_option(cl, "stream-seed", opt.seed, 0, 999999999);
  if (cl.has("fps")) {
    const auto v = cl.get("fps");
    char* end = nullptr;
    const double fps = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(fps > 0.0) || fps > 1000.0) {
      throw std::invalid_argument("--fps '" + v + "': expected frames per second, a number in (0, 1000]");
    }
    opt.fps = fps;
  }
  if (!cl.has("vote")) return {};
  if (cl.values("vote").size() > 1) {
    throw std::invalid_argument("--vote takes one comma-separated list of windows (e.g. --vote 1,5,10,e0.1)");
  }
  return hv::parse_windows(cl.get("vote"), "--vote");
}

int eval(const CommandLine& cl) {
  hv::set_torch_threads(static_cast<int>(cl.number("threads", 2)));
  StreamOptions opt;
  const auto windows = vote_windows(cl, opt);
  const auto clf = hv::GraspClassifier::load(cl.require("model"));
  const auto& classes = clf.net().spec().classes;
  const auto data = hv::load_grasp_dir(cl.require("test"), classes, hv::split_list(cl.get("unknown", "")),
                                       sessions(cl, "3"));
  std::vector<std::string> seq;
  for (std::size_t i = 0; i < data.x.size(); ++i) seq.push_back(data.object[i] + "_" + data.group[i]);
  const auto& net = clf.net();
  // a normalising model: statistics updated causally over the recordings in one fixed-seed order
  const auto logits = causal_logits(net, data.x, seq, opt.seed);
  auto j = evaluate(clf, logits, data.label, "hoi " + std::to_string(classes.size()) + " classes", seq, windows, opt);
  if (net.normalises()) {  // the upper bound: every frame normalised by the whole held-out session's statistics
    auto diag_opt = opt;
    diag_opt.orders = 0;
    const auto s = sessions_of(data);
    const auto d = evaluate(clf, logits_by_session(net, data.x, s, data.x, s), data.label, "session statistics", seq,
                            windows, diag_opt);
    nlohmann::json votes = nlohmann::json::array();
    for (const auto& v : d["votes"]) votes.push_back({{"window", v["window"]}, {"frames", v["frames"]}, {"argmax_accuracy", v["argmax"]["accuracy"]}});
    j["input_norm"] = {{"mode", hv::to_string(net.spec().input_norm)}, {"prior_weight", net.spec().norm_prior},
                       {"causal_order_seed", opt.seed},
                       {"noncausal_whole_session_stats", {{"argmax_accuracy", d["argmax"]["accuracy"]},
                                                          {"accepted_accuracy", d["accepted_accuracy"]},
                                                          {"known_rejected_fraction", d["known_rejected_fraction"]},
                                                          {"votes", votes}}}};
  }
  if (cl.has("dump")) {  // per-frame logits, e.g. to compare models or combinations offline
    hrc::ml::write_json(cl.get("dump"), {{"classes", classes}, {"label", data.label}, {"recording", seq},
                                         {"logits", logits}});
  }
  write_outputs(cl, j);
  if (cl.has("json")) {
    std::cout << j.dump(2) << '\n';
  } else {
    print_summary(j);
  }
  return 0;
}

int combine(const CommandLine& cl) {
  std::vector<hv::LandmarkNet> parts;
  for (const auto& d : cl.values("models")) parts.push_back(hv::LandmarkNet::load(d, hv::kGraspModelFormat));
  if (parts.size() < 2) throw std::runtime_error("combine needs at least two model directories");
  auto net = hv::LandmarkNet::combine(std::move(parts));
  net.save(cl.require("out"));
  std::printf("combined %zu members into %s\n", net.members(), cl.require("out").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return hrc::ml::run_subcommands(argc, argv, "hrc-hoi", kHelp, {{"train", train}, {"eval", eval}, {"combine", combine}});
}
