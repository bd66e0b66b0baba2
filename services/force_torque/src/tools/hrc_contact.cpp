// hrc-contact: train, evaluate and replay the contact-primitive classifier.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "contact/contact_classifier.hpp"
#include "contact/contact_model.hpp"
#include "contact/dataset.hpp"
#include "hrc/ml/cli.hpp"
#include "hrc/ml/metrics.hpp"
#include "hrc/ml/plot.hpp"
#include "hrc/ml/report.hpp"

namespace fs = std::filesystem;
namespace ft = hrc::force_torque;
using hrc::ml::CommandLine;

namespace {

constexpr const char* kHelp = R"(hrc-contact: contact-primitive (PULL/PUSH/SHAKE/TWIST) classifier

  hrc-contact train --data <csv...> --out <model-dir> [--arch paper|cnn] [--epochs N]
                    [--window N (20)] [--norm zscore|minmax|none] [--baseline none|first]
                    [--augment] [--lr X] [--batch N] [--seed S] [--threads N] [--ensemble K]
  hrc-contact combine --models <model-dir...> --out <model-dir>
  hrc-contact eval  --model <model-dir> --test <csv...> [--json] [--report r.json] [--png cm.png]
  hrc-contact onset --model <model-dir> --data <continuous json...> [--json]
                    [--force-threshold N] [--torque-threshold Nm] [--sustain samples]

--baseline first subtracts each window's first sample (per channel) before normalisation.
--ensemble K trains K networks with seeds S..S+K-1 into one model (mean of their softmax outputs);
combine joins separately trained models of the same spec and training data into one ensemble.

Data: /work/shared/data/contact-primitives (cross-user protocol: train Mar P Ro V, test Maf Ru).
onset resamples each recording to 100 Hz, runs the online pipeline (offset, trigger, window,
classify) and counts triggers against the primitives performed (5 per 5<prim>*.json, 0 in drift*).
)";

std::vector<fs::path> paths(const CommandLine& cl, const std::string& key) {
  std::vector<fs::path> out;
  for (const auto& v : cl.values(key)) out.emplace_back(v);
  if (out.empty()) throw std::invalid_argument("option --" + key + " needs at least one file");
  return out;
}

int train(const CommandLine& cl) {
  ft::ModelSpec spec;
  spec.arch = cl.get("arch", "paper");
  spec.window = static_cast<std::size_t>(cl.number("window", 20));
  spec.norm = cl.get("norm", "zscore");
  spec.baseline = cl.get("baseline", "none");
  ft::TrainConfig cfg;
  cfg.epochs = static_cast<int>(cl.number("epochs", 60));
  cfg.lr = cl.number("lr", 1e-3);
  cfg.batch = static_cast<std::size_t>(cl.number("batch", 64));
  cfg.seed = static_cast<std::uint64_t>(cl.number("seed", 1));
  cfg.threads = static_cast<int>(cl.number("threads", 2));
  cfg.augment = cl.has("augment");
  cfg.ensemble = static_cast<int>(cl.number("ensemble", 1));
  cfg.verbose = true;
  const auto data = ft::load_windows(paths(cl, "data"));
  const auto t0 = std::chrono::steady_clock::now();
  const auto model = ft::ContactModel::train(spec, data, cfg);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fs::path out = cl.require("out");
  model.save(out);
  std::printf("trained %s x%zu (%zu parameters) on %zu windows in %.1f s -> %s\n", spec.arch.c_str(),
              model.members(), model.parameter_count(), data.size(), secs, out.c_str());
  return 0;
}

int combine(const CommandLine& cl) {
  std::vector<ft::ContactModel> models;
  for (const auto& m : paths(cl, "models")) models.push_back(ft::ContactModel::load(m));
  const auto model = ft::ContactModel::combine(std::move(models));
  const fs::path out = cl.require("out");
  model.save(out);
  std::printf("ensemble of %zu %s networks (%zu parameters) -> %s\n", model.members(), model.spec().arch.c_str(),
              model.parameter_count(), out.c_str());
  return 0;
}

int eval(const CommandLine& cl) {
  ft::set_torch_threads(static_cast<int>(cl.number("threads", 2)));
  const auto model = ft::ContactModel::load(cl.require("model"));
  const auto data = ft::load_windows(paths(cl, "test"));
  const auto probs = model.predict(data);
  hrc::ml::ConfusionMatrix cm(model.spec().classes);
  for (std::size_t i = 0; i < data.size(); ++i) cm.add_probs(data[i].label, probs[i]);
  const auto rep = cm.report();
  auto j = hrc::ml::to_json(rep);
  j["title"] = "contact " + model.spec().arch + (model.members() > 1 ? " x" + std::to_string(model.members()) : "") +
               " " + std::to_string(model.spec().window) + " samples";
  j["model"] = {{"arch", model.spec().arch}, {"window", model.spec().window}, {"norm", model.spec().norm},
                {"baseline", model.spec().baseline}, {"members", model.members()},
                {"parameters", model.parameter_count()}};
  if (cl.has("report")) hrc::ml::write_json(cl.get("report"), j);
  if (cl.has("png")) {
    const fs::path rj = cl.has("report") ? fs::path(cl.get("report")) : fs::path(cl.get("png") + ".json");
    if (!cl.has("report")) hrc::ml::write_json(rj, j);
    const auto out = hrc::ml::plot_confusion_matrix(rj, cl.get("png"));
    if (!out.written) std::fprintf(stderr, "warning: no PNG written: %s\n", out.message.c_str());
  }
  if (cl.has("json")) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << hrc::ml::to_text(rep);
  }
  return 0;
}

/// Primitive performed in a continuous recording, from its file name; -1 mixed, -2 idle drift.
int performed_label(const std::string& name) {
  if (name.find("drift") != std::string::npos) return -2;
  if (name.find("pull") != std::string::npos) return 0;
  if (name.find("push") != std::string::npos) return 1;
  if (name.find("shake") != std::string::npos || name.find("hsake") != std::string::npos) return 2;
  if (name.find("twist") != std::string::npos) return 3;
  return -1;
}

int onset(const CommandLine& cl) {
  ft::set_torch_threads(1);
  const auto model = ft::ContactModel::load(cl.require("model"));
  ft::TriggerConfig tc;
  tc.force_threshold = cl.number("force-threshold", tc.force_threshold);
  tc.torque_threshold = cl.number("torque-threshold", tc.torque_threshold);
  tc.sustain_samples = static_cast<std::size_t>(cl.number("sustain", static_cast<double>(tc.sustain_samples)));
  nlohmann::json files = nlohmann::json::array();
  std::size_t performed = 0, triggered = 0, false_idle = 0, labelled = 0, correct = 0;
  double idle_s = 0;
  for (const auto& f : paths(cl, "data")) {
    const auto rec = ft::resample(ft::load_recording_json(f), tc.rate_hz);
    ft::ContactClassifier clf(tc, model);
    clf.armed(true);
    std::vector<std::string> seen;
    const int label = performed_label(rec.name);
    std::size_t ok = 0;
    for (std::size_t i = 0; i < rec.t.size(); ++i) {
      if (auto p = clf.push(rec.t[i], rec.samples[i])) {
        seen.push_back(model.spec().classes[static_cast<std::size_t>(p->type)]);
        if (label >= 0 && static_cast<int>(p->type) == label) ++ok;
      }
    }
    const std::size_t perf = label == -2 ? 0 : 5;
    performed += perf;
    if (label == -2) { false_idle += seen.size(); idle_s += rec.t.back() - rec.t.front(); } else { triggered += seen.size(); }
    if (label >= 0) { labelled += std::min(seen.size(), perf); correct += std::min(ok, perf); }
    files.push_back({{"file", f.string()}, {"performed", perf}, {"triggered", seen.size()}, {"classes", seen},
                     {"correct", ok}});
    if (!cl.has("json")) {
      std::printf("%-60s performed %zu triggered %2zu correct %zu :", f.c_str(), perf, seen.size(), ok);
      for (const auto& s : seen) std::printf(" %s", s.c_str());
      std::printf("\n");
    }
  }
  nlohmann::json j{{"files", files}, {"performed", performed}, {"triggered", triggered},
                   {"false_triggers_idle", false_idle}, {"idle_seconds", idle_s},
                   {"classified_correct", correct}, {"classified_single_type", labelled}};
  if (cl.has("json")) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf("primitives performed %zu, triggered %zu; false triggers on idle drift: %zu in %.0f s; "
                "correct class (single-primitive files) %zu/%zu\n",
                performed, triggered, false_idle, idle_s, correct, labelled);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return hrc::ml::run_subcommands(argc, argv, "hrc-contact", kHelp, {{"train", train}, {"eval", eval}, {"combine", combine}, {"onset", onset}});
}
