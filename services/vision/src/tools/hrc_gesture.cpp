// hrc-gesture: train and evaluate the hand-gesture classifier (A/F/L/Y/NONE) on synthetic
// landmark sequences, with per-class logit thresholds and the Algorithm 1 filter.
#include <cstdio>
#include <iostream>

#include "calibration.hpp"
#include "gesture/gesture_filter.hpp"
#include "gesture/gesture_synth.hpp"
#include "hrc/ml/cli.hpp"
#include "hrc/ml/metrics.hpp"
#include "hrc/ml/plot.hpp"
#include "hrc/ml/report.hpp"
#include "hrc/ml/thresholds.hpp"

namespace hv = hrc::vision;
using hrc::ml::CommandLine;

namespace {

constexpr const char* kFormat = "hrc-gesture-model";
constexpr std::size_t kNone = 4;
constexpr const char* kHelp = R"(hrc-gesture: hand gestures A/F/L/Y + NONE from 21 hand landmarks

  hrc-gesture train --out <model-dir> [--people 8] [--frames 500] [--epochs 30] [--arch cnn|mlp]
                    [--min-recall 0.9] [--seed 1] [--threads N]
  hrc-gesture eval  --model <model-dir> [--people 6] [--segments 30] [--n 10] [--wmin 0.3]
                    [--fps 20] [--seed 1000] [--json] [--report r.json] [--png cm.png]

Data are synthetic (see src/core/gesture/gesture_synth.hpp): train uses people from --seed, the
calibration (thresholds on NONE data, filter confusion matrix) other people, eval unseen people.
eval reports, per frame, the false-positive rate on NONE frames and the latency from the start of a
held gesture to its first correct output, without and with the filter (N, w_min).
)";

std::size_t decide(const std::vector<float>& logits, const std::vector<float>& thr) {
  const auto k = hrc::ml::apply_thresholds(logits, thr);
  return k ? *k : kNone;
}

int train(const CommandLine& cl) {
  const auto seed = static_cast<std::uint64_t>(cl.number("seed", 1));
  const auto people = static_cast<std::size_t>(cl.number("people", 8));
  const auto frames = static_cast<std::size_t>(cl.number("frames", 500));
  const std::vector<hv::Gesture> four{hv::Gesture::A, hv::Gesture::F, hv::Gesture::L, hv::Gesture::Y};
  hv::GestureSynth synth(seed);
  const auto train = synth.frames(four, frames, people);
  hv::LandmarkNetSpec spec;
  spec.format = kFormat;
  spec.arch = cl.get("arch", "cnn");
  spec.classes = {"A", "F", "L", "Y"};
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = static_cast<int>(cl.number("epochs", 30));
  cfg.threads = static_cast<int>(cl.number("threads", 2));
  cfg.seed = seed;
  cfg.rotate_deg = 0;  // the generator already rotates
  cfg.verbose = true;
  auto net = hv::LandmarkNet::train(spec, train.frames, train.label, cfg);
  // Calibration on other people: positives and NONE data.
  hv::GestureSynth cal_synth(seed + 7919);
  auto cal = cal_synth.frames(four, frames / 4, people);
  const auto none = cal_synth.frames({hv::Gesture::None}, frames, people);
  cal.frames.insert(cal.frames.end(), none.frames.begin(), none.frames.end());
  cal.label.insert(cal.label.end(), none.label.begin(), none.label.end());
  const auto logits = net.logits(cal.frames);
  std::vector<int> truth;
  for (auto l : cal.label) truth.push_back(l == kNone ? -1 : static_cast<int>(l));
  const auto choices = hv::calibrate_thresholds(logits, truth, 4, cl.number("min-recall", 0.9));
  net.spec().thresholds = hv::threshold_values(choices);
  std::vector<std::vector<std::size_t>> counts(5, std::vector<std::size_t>(5, 0));
  for (std::size_t i = 0; i < logits.size(); ++i) ++counts[cal.label[i]][decide(logits[i], net.spec().thresholds)];
  net.spec().extra = {{"filter_cm", hv::column_normalise(counts)}, {"calib_counts", counts}, {"train_people", people},
                      {"seed", seed}};
  net.save(cl.require("out"));
  std::printf("trained %s on %zu synthetic frames; thresholds:", spec.arch.c_str(), train.frames.size());
  for (std::size_t c = 0; c < 4; ++c) {
    std::printf(" %s %.2f (P %.3f R %.3f)", spec.classes[c].c_str(), choices[c].threshold, choices[c].precision,
                choices[c].recall);
  }
  std::printf("\n");
  return 0;
}

struct RunStats {
  hrc::ml::ConfusionMatrix cm{hv::gesture_class_names()};
  std::size_t none_frames{0}, none_fp{0}, segments{0}, detected{0}, latency_frames{0};
};

nlohmann::json stats_json(const RunStats& s, double fps) {
  auto rep = s.cm.report();
  auto j = hrc::ml::to_json(rep);
  const double lat = s.detected ? double(s.latency_frames) / double(s.detected) : 0.0;
  j["none_fpr"] = s.none_frames ? double(s.none_fp) / double(s.none_frames) : 0.0;
  j["none_frames"] = s.none_frames;
  j["gesture_segments"] = s.segments;
  j["segments_detected"] = s.detected;
  j["mean_latency_frames"] = lat;
  j["mean_latency_ms"] = 1000.0 * lat / fps;
  double pos_tp = 0, pos_pred = 0;
  for (std::size_t c = 0; c < 4; ++c) {
    pos_tp += double(rep.per_class[c].tp);
    pos_pred += double(rep.per_class[c].tp + rep.per_class[c].fp);
  }
  j["positive_precision"] = pos_pred > 0 ? pos_tp / pos_pred : 0.0;
  return j;
}

void account(RunStats& s, const hv::GestureSequence& seq, const std::vector<std::size_t>& out) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    s.cm.add(seq.label[i], out[i]);
    if (seq.label[i] == kNone) { ++s.none_frames; s.none_fp += out[i] != kNone; }
  }
  for (std::size_t i = 0; i < out.size();) {  // held gesture segments
    if (seq.label[i] == kNone || seq.transition[i]) { ++i; continue; }
    std::size_t e = i;
    while (e < out.size() && seq.label[e] == seq.label[i] && !seq.transition[e]) ++e;
    ++s.segments;
    for (std::size_t k = i; k < e; ++k) {
      if (out[k] == seq.label[i]) { ++s.detected; s.latency_frames += k - i; break; }
    }
    i = e;
  }
}

int eval(const CommandLine& cl) {
  hv::set_torch_threads(static_cast<int>(cl.number("threads", 2)));
  const auto net = hv::LandmarkNet::load(cl.require("model"), kFormat);
  if (!net.spec().extra.contains("filter_cm")) throw hv::ModelError("model has no field 'extra.filter_cm'");
  const auto cm = net.spec().extra["filter_cm"].get<std::vector<std::vector<double>>>();
  const auto n = static_cast<std::size_t>(cl.number("n", 10));
  const double wmin = cl.number("wmin", 0.3), fps = cl.number("fps", 20);
  hv::GestureSynth synth(static_cast<std::uint64_t>(cl.number("seed", 1000)));
  RunStats argmax, raw, filt;
  for (std::size_t p = 0; p < static_cast<std::size_t>(cl.number("people", 6)); ++p) {
    const auto person = synth.random_person();
    const auto seq = synth.sequence(person, static_cast<std::size_t>(cl.number("segments", 30)), 20, 40, 6, 0.3);
    const auto logits = net.logits(seq.frames);
    hv::GestureFilter filter(cm, n, wmin);
    std::vector<std::size_t> a, r, f;
    for (const auto& l : logits) {
      a.push_back(hrc::ml::argmax(l));
      r.push_back(decide(l, net.spec().thresholds));
      (void)filter.push(r.back());
      f.push_back(filter.decision());
    }
    account(argmax, seq, a);
    account(raw, seq, r);
    account(filt, seq, f);
  }
  nlohmann::json j{{"argmax", stats_json(argmax, fps)}, {"thresholds", stats_json(raw, fps)},
                   {"thresholds_filter", stats_json(filt, fps)}, {"n", n}, {"w_min", wmin}, {"fps", fps}};
  j["filter_latency_added_ms"] = j["thresholds_filter"]["mean_latency_ms"].get<double>() -
                                 j["thresholds"]["mean_latency_ms"].get<double>();
  if (cl.has("report")) hrc::ml::write_json(cl.get("report"), j);
  if (cl.has("png")) {
    const std::string rj = cl.get("png") + ".json";
    auto col = j["thresholds_filter"];
    col["title"] = "gesture thresholds+filter";
    hrc::ml::write_json(rj, col);
    const auto out = hrc::ml::plot_confusion_matrix(rj, cl.get("png"));
    if (!out.written) std::fprintf(stderr, "warning: no PNG written: %s\n", out.message.c_str());
  }
  if (cl.has("json")) {
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  for (const char* k : {"argmax", "thresholds", "thresholds_filter"}) {
    const auto& s = j[k];
    std::printf("%-18s NONE FPR %.4f  positive precision %.4f  accuracy %.4f  detected %zu/%zu  latency %.1f ms\n", k,
                s["none_fpr"].get<double>(), s["positive_precision"].get<double>(), s["accuracy"].get<double>(),
                s["segments_detected"].get<std::size_t>(), s["gesture_segments"].get<std::size_t>(),
                s["mean_latency_ms"].get<double>());
  }
  std::printf("filter (N=%zu, w_min=%.2f) adds %.1f ms mean latency at %.0f FPS\n", n, wmin,
              j["filter_latency_added_ms"].get<double>(), fps);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return hrc::ml::run_subcommands(argc, argv, "hrc-gesture", kHelp, {{"train", train}, {"eval", eval}});
}
