// The only translation unit of the contact core that includes libtorch.
#include "contact/contact_model.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hrc::force_torque {

namespace {

constexpr int kFormatVersion = 2;  // 2: baseline, members (1 is still read)
namespace nn = torch::nn;

nn::Sequential make_net(const ModelSpec& s) {
  const auto c = static_cast<std::int64_t>(s.channels);
  const auto t = static_cast<std::int64_t>(s.window);
  const auto k = static_cast<std::int64_t>(s.classes.size());
  if (s.arch == "paper") {
    return nn::Sequential(nn::Flatten(), nn::Linear(c * t, 64), nn::ReLU(), nn::Linear(64, 32), nn::SELU(),
                          nn::Linear(32, 32), nn::SELU(), nn::Dropout(0.2), nn::Linear(32, k));
  }
  if (s.arch == "cnn") {
    return nn::Sequential(
        nn::Conv1d(nn::Conv1dOptions(c, 32, 5).padding(2)), nn::BatchNorm1d(32), nn::ReLU(),
        nn::Conv1d(nn::Conv1dOptions(32, 64, 5).padding(2)), nn::BatchNorm1d(64), nn::ReLU(),
        nn::MaxPool1d(nn::MaxPool1dOptions(2)),
        nn::Conv1d(nn::Conv1dOptions(64, 64, 3).padding(1)), nn::BatchNorm1d(64), nn::ReLU(),
        nn::AdaptiveAvgPool1d(nn::AdaptiveAvgPool1dOptions(1)), nn::Flatten(), nn::Dropout(0.3),
        nn::Linear(64, k));
  }
  throw ModelError("unknown architecture '" + s.arch + "' (expected paper or cnn)");
}

/// [N, C, T] normalised input tensor from row-major (time, channel) windows.
torch::Tensor to_input(const ModelSpec& s, const std::vector<const float*>& rows,
                       const std::vector<std::size_t>& starts) {
  const auto n = static_cast<std::int64_t>(rows.size());
  torch::Tensor x = torch::empty({n, static_cast<std::int64_t>(s.window), static_cast<std::int64_t>(s.channels)});
  auto acc = x.accessor<float, 3>();
  for (std::int64_t i = 0; i < n; ++i) {
    const float* base = rows[static_cast<std::size_t>(i)] + starts[static_cast<std::size_t>(i)] * s.channels;
    const bool first = s.baseline == "first";
    for (std::size_t tt = 0; tt < s.window; ++tt) {
      for (std::size_t ch = 0; ch < s.channels; ++ch) {
        float v = base[tt * s.channels + ch] - (first ? base[ch] : 0.f);
        if (s.norm != "none") v = (v - s.offset[ch]) / s.scale[ch];
        acc[i][static_cast<std::int64_t>(tt)][static_cast<std::int64_t>(ch)] = v;
      }
    }
  }
  return x.permute({0, 2, 1}).contiguous();
}

void fit_normalisation(ModelSpec& s, const std::vector<LabelledWindow>& data) {
  s.offset.assign(s.channels, 0.f);
  s.scale.assign(s.channels, 1.f);
  if (s.norm == "none") return;
  if (s.norm != "zscore" && s.norm != "minmax") throw ModelError("unknown normalisation '" + s.norm + "'");
  if (s.baseline != "none" && s.baseline != "first") throw ModelError("unknown baseline '" + s.baseline + "' (expected none or first)");
  const bool first = s.baseline == "first";
  std::vector<double> sum(s.channels, 0), sq(s.channels, 0), lo(s.channels, 1e30), hi(s.channels, -1e30);
  double n = 0;
  for (const auto& w : data) {
    for (std::size_t tt = 0; tt < s.window; ++tt, n += 1) {
      for (std::size_t ch = 0; ch < s.channels; ++ch) {
        const double v = w.data[tt * s.channels + ch] - (first ? w.data[ch] : 0.f);
        sum[ch] += v; sq[ch] += v * v; lo[ch] = std::min(lo[ch], v); hi[ch] = std::max(hi[ch], v);
      }
    }
  }
  for (std::size_t ch = 0; ch < s.channels; ++ch) {
    const double mean = sum[ch] / n;
    const double sd = std::sqrt(std::max(1e-12, sq[ch] / n - mean * mean));
    s.offset[ch] = static_cast<float>(s.norm == "zscore" ? mean : lo[ch]);
    s.scale[ch] = static_cast<float>(s.norm == "zscore" ? sd : std::max(1e-6, hi[ch] - lo[ch]));
  }
}

nlohmann::json spec_json(const ModelSpec& s, std::size_t members) {
  return {{"format", "hrc-contact-model"}, {"version", kFormatVersion}, {"arch", s.arch},
          {"input", {{"channels", s.channels}, {"window", s.window}, {"rate_hz", 100}}},
          {"normalisation", {{"kind", s.norm}, {"baseline", s.baseline}, {"offset", s.offset}, {"scale", s.scale}}},
          {"classes", s.classes}, {"members", members}};
}

[[noreturn]] void field_error(const std::filesystem::path& f, const std::string& field, const std::string& expected,
                              const std::string& found) {
  throw ModelError("model file '" + f.string() + "': field '" + field + "': expected " + expected + ", found " + found);
}

ModelSpec parse_spec(const std::filesystem::path& f, const nlohmann::json& j, std::size_t& members) {
  auto need = [&](const nlohmann::json& o, const char* key, const std::string& path) -> const nlohmann::json& {
    if (!o.contains(key)) field_error(f, path, "a value", "nothing (missing)");
    return o.at(key);
  };
  if (need(j, "format", "format") != "hrc-contact-model") field_error(f, "format", "\"hrc-contact-model\"", j["format"].dump());
  const auto& ver = need(j, "version", "version");
  if (ver != 1 && ver != kFormatVersion) field_error(f, "version", "1 or " + std::to_string(kFormatVersion), ver.dump());
  members = 1;
  if (ver == kFormatVersion) {
    const auto& m = need(j, "members", "members");
    if (!m.is_number_unsigned() || m.get<std::size_t>() < 1 || m.get<std::size_t>() > 64) {
      field_error(f, "members", "1..64", m.dump());
    }
    members = m.get<std::size_t>();
  }
  ModelSpec s;
  s.arch = need(j, "arch", "arch").get<std::string>();
  if (s.arch != "paper" && s.arch != "cnn") field_error(f, "arch", "\"paper\" or \"cnn\"", '"' + s.arch + '"');
  const auto& in = need(j, "input", "input");
  s.channels = need(in, "channels", "input.channels").get<std::size_t>();
  if (s.channels != kChannels) field_error(f, "input.channels", std::to_string(kChannels), std::to_string(s.channels));
  s.window = need(in, "window", "input.window").get<std::size_t>();
  if (s.window < 4 || s.window > 50) field_error(f, "input.window", "4..50", std::to_string(s.window));
  const auto& nm = need(j, "normalisation", "normalisation");
  s.norm = need(nm, "kind", "normalisation.kind").get<std::string>();
  if (s.norm != "zscore" && s.norm != "minmax" && s.norm != "none") {
    field_error(f, "normalisation.kind", "\"zscore\", \"minmax\" or \"none\"", '"' + s.norm + '"');
  }
  s.baseline = nm.value("baseline", std::string("none"));
  if (s.baseline != "none" && s.baseline != "first") {
    field_error(f, "normalisation.baseline", "\"none\" or \"first\"", '"' + s.baseline + '"');
  }
  s.offset = need(nm, "offset", "normalisation.offset").get<std::vector<float>>();
  s.scale = need(nm, "scale", "normalisation.scale").get<std::vector<float>>();
  if (s.offset.size() != s.channels || s.scale.size() != s.channels) {
    field_error(f, "normalisation.offset/scale", std::to_string(s.channels) + " values",
                std::to_string(s.offset.size()) + "/" + std::to_string(s.scale.size()));
  }
  s.classes = need(j, "classes", "classes").get<std::vector<std::string>>();
  if (s.classes != contact_class_names()) field_error(f, "classes", "[PULL,PUSH,SHAKE,TWIST]", j["classes"].dump());
  return s;
}

std::string shape_str(const std::vector<std::int64_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s + "]";
}

/// torch::load replaces tensors without checking their shapes: compare with the architecture.
void check_shapes(const std::filesystem::path& f, const ModelSpec& s,
                  const std::vector<std::pair<std::string, std::vector<std::int64_t>>>& expected,
                  const nn::Sequential& net) {
  const auto loaded = net->named_parameters();
  for (const auto& [name, shape] : expected) {
    const auto* p = loaded.find(name);
    const auto found = p ? p->sizes().vec() : std::vector<std::int64_t>{};
    if (found != shape) {
      throw ModelError("model file '" + f.string() + "': weights do not match architecture '" + s.arch +
                       "' with input " + std::to_string(s.channels) + "x" + std::to_string(s.window) +
                       ": parameter '" + name + "' expected shape " + shape_str(shape) + ", found " +
                       shape_str(found));
    }
  }
}

}  // namespace

struct ContactModel::Impl {
  ModelSpec spec;
  std::vector<nn::Sequential> nets;  ///< one per ensemble member
};

ContactModel::ContactModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ContactModel::ContactModel(ContactModel&&) noexcept = default;
ContactModel& ContactModel::operator=(ContactModel&&) noexcept = default;
ContactModel::~ContactModel() = default;

void set_torch_threads(int n) { torch::set_num_threads(n); }

ContactModel ContactModel::create(const ModelSpec& spec, std::uint64_t seed) {
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->spec = spec;
  if (impl->spec.offset.empty()) impl->spec.offset.assign(spec.channels, 0.f);
  if (impl->spec.scale.empty()) impl->spec.scale.assign(spec.channels, 1.f);
  impl->nets.push_back(make_net(spec));
  impl->nets.back()->eval();
  return ContactModel(std::move(impl));
}

ContactModel ContactModel::train(ModelSpec spec, const std::vector<LabelledWindow>& data, const TrainConfig& cfg) {
  if (data.empty()) throw ModelError("no training windows");
  for (const auto& w : data) {
    if (w.steps < spec.window) throw ModelError("training window shorter than model window " + std::to_string(spec.window));
  }
  if (cfg.ensemble < 1) throw ModelError("ensemble size must be at least 1");
  torch::set_num_threads(cfg.threads);
  fit_normalisation(spec, data);
  if (cfg.ensemble > 1) {
    std::vector<ContactModel> members;
    for (int k = 0; k < cfg.ensemble; ++k) {
      TrainConfig one = cfg;
      one.ensemble = 1;
      one.seed = cfg.seed + static_cast<std::uint64_t>(k);
      if (cfg.verbose) std::fprintf(stderr, "ensemble member %d/%d (seed %llu)\n", k + 1, cfg.ensemble,
                                    static_cast<unsigned long long>(one.seed));
      members.push_back(train(spec, data, one));
    }
    return combine(std::move(members));
  }
  ContactModel model = create(spec, cfg.seed);
  auto& net = model.impl_->nets.front();
  net->train();
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
  std::mt19937_64 rng(cfg.seed);
  const std::size_t n = data.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    for (std::size_t b = 0; b < n; b += cfg.batch) {
      const std::size_t e = std::min(n, b + cfg.batch);
      std::vector<const float*> rows;
      std::vector<std::size_t> starts;
      std::vector<std::int64_t> labels;
      for (std::size_t i = b; i < e; ++i) {
        const auto& w = data[order[i]];
        rows.push_back(w.data.data());
        const std::size_t max_shift = std::min<std::size_t>(5, w.steps - spec.window);
        starts.push_back(cfg.augment && max_shift > 0 ? rng() % (max_shift + 1) : 0);
        labels.push_back(static_cast<std::int64_t>(w.label));
      }
      torch::Tensor x = to_input(spec, rows, starts);
      if (cfg.augment) {
        const auto bs = x.size(0);
        x = x * (1.0 + 0.15 * torch::randn({bs, 1, 1})) + 0.05 * torch::randn_like(x);
      }
      const torch::Tensor y = torch::tensor(labels, torch::kLong);
      opt.zero_grad();
      torch::Tensor loss = torch::nn::functional::cross_entropy(net->forward(x), y);
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>() * static_cast<double>(e - b);
    }
    if (cfg.verbose && (epoch % 10 == 9 || epoch == cfg.epochs - 1)) {
      std::fprintf(stderr, "epoch %d loss %.4f\n", epoch + 1, loss_sum / static_cast<double>(n));
    }
  }
  net->eval();
  return model;
}

ContactModel ContactModel::combine(std::vector<ContactModel> models) {
  if (models.empty()) throw ModelError("an ensemble needs at least one model");
  auto impl = std::make_unique<Impl>();
  impl->spec = models.front().spec();
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto& s = models[i].spec();
    const auto& r = impl->spec;
    std::string diff;
    if (s.arch != r.arch) diff = "arch '" + s.arch + "' vs '" + r.arch + "'";
    else if (s.channels != r.channels || s.window != r.window) diff = "input shape";
    else if (s.norm != r.norm || s.baseline != r.baseline) diff = "normalisation kind or baseline";
    else if (s.offset != r.offset || s.scale != r.scale) diff = "normalisation values (trained on other data?)";
    else if (s.classes != r.classes) diff = "classes";
    if (!diff.empty()) throw ModelError("cannot combine model " + std::to_string(i) + " with model 0: different " + diff);
    for (auto& n : models[i].impl_->nets) impl->nets.push_back(std::move(n));
  }
  return ContactModel(std::move(impl));
}

void ContactModel::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  std::ofstream meta(dir / "meta.json");
  if (!meta) throw ModelError("cannot write '" + (dir / "meta.json").string() + "'");
  meta << spec_json(impl_->spec, impl_->nets.size()).dump(2) << '\n';
  const auto weights = (dir / "weights.pt").string();
  if (impl_->nets.size() == 1) {
    torch::save(impl_->nets.front(), weights);
    return;
  }
  torch::serialize::OutputArchive top;
  for (std::size_t k = 0; k < impl_->nets.size(); ++k) {
    torch::serialize::OutputArchive member;
    impl_->nets[k]->save(member);
    top.write("member_" + std::to_string(k), member);
  }
  top.save_to(weights);
}

ContactModel ContactModel::load(const std::filesystem::path& dir) {
  const auto meta_file = dir / "meta.json";
  const auto weights = dir / "weights.pt";
  if (!std::filesystem::is_directory(dir)) throw ModelError("model directory '" + dir.string() + "' does not exist");
  std::ifstream in(meta_file);
  if (!in) throw ModelError("model file '" + meta_file.string() + "' is missing");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ModelError("model file '" + meta_file.string() + "' is not valid JSON: " + e.what());
  }
  std::size_t members = 1;
  ContactModel model = create(parse_spec(meta_file, j, members));
  for (std::size_t k = 1; k < members; ++k) model.impl_->nets.push_back(make_net(model.spec()));
  if (!std::filesystem::exists(weights)) throw ModelError("model file '" + weights.string() + "' is missing");
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& p : model.impl_->nets.front()->named_parameters()) expected.emplace_back(p.key(), p.value().sizes().vec());
  const std::string what = "weights do not match architecture '" + model.spec().arch + "' with input " +
                           std::to_string(model.spec().channels) + "x" + std::to_string(model.spec().window);
  try {
    if (members == 1) {
      torch::load(model.impl_->nets.front(), weights.string());
    } else {
      torch::serialize::InputArchive top;
      top.load_from(weights.string());
      for (std::size_t k = 0; k < members; ++k) {
        torch::serialize::InputArchive member;
        const std::string key = "member_" + std::to_string(k);
        if (!top.try_read(key, member)) {
          throw ModelError("model file '" + weights.string() + "': meta.json declares " + std::to_string(members) +
                           " ensemble members, '" + key + "' is missing");
        }
        model.impl_->nets[k]->load(member);
      }
    }
  } catch (const c10::Error& e) {
    throw ModelError("model file '" + weights.string() + "': " + what + " (" + std::to_string(members) +
                     " member(s)): " + e.what_without_backtrace());
  }
  for (auto& net : model.impl_->nets) {
    check_shapes(weights, model.spec(), expected, net);
    net->eval();
  }
  return model;
}

std::vector<std::vector<float>> ContactModel::predict(const std::vector<std::vector<float>>& windows) const {
  const auto& s = impl_->spec;
  std::vector<std::vector<float>> out;
  if (windows.empty()) return out;
  std::vector<const float*> rows;
  for (const auto& w : windows) {
    if (w.size() < s.window * s.channels) throw ModelError("input window shorter than model window");
    rows.push_back(w.data());
  }
  torch::NoGradGuard guard;
  const torch::Tensor x = to_input(s, rows, std::vector<std::size_t>(rows.size(), 0));
  torch::Tensor p = torch::softmax(impl_->nets.front()->forward(x), 1);
  for (std::size_t k = 1; k < impl_->nets.size(); ++k) p = p + torch::softmax(impl_->nets[k]->forward(x), 1);
  if (impl_->nets.size() > 1) p = p / static_cast<double>(impl_->nets.size());
  auto acc = p.accessor<float, 2>();
  for (std::int64_t i = 0; i < p.size(0); ++i) {
    std::vector<float> row(static_cast<std::size_t>(p.size(1)));
    for (std::int64_t c = 0; c < p.size(1); ++c) row[static_cast<std::size_t>(c)] = acc[i][c];
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<std::vector<float>> ContactModel::predict(const std::vector<LabelledWindow>& windows) const {
  std::vector<std::vector<float>> raw;
  raw.reserve(windows.size());
  for (const auto& w : windows) raw.push_back(w.data);
  return predict(raw);
}

const ModelSpec& ContactModel::spec() const { return impl_->spec; }

std::size_t ContactModel::members() const { return impl_->nets.size(); }

std::size_t ContactModel::parameter_count() const {
  std::size_t n = 0;
  for (const auto& net : impl_->nets) {
    for (const auto& p : net->parameters()) n += static_cast<std::size_t>(p.numel());
  }
  return n;
}

std::vector<std::int64_t> ContactModel::output_shape(std::int64_t n) const {
  torch::NoGradGuard guard;
  const auto& s = impl_->spec;
  const auto y = impl_->nets.front()->forward(torch::zeros({n, static_cast<std::int64_t>(s.channels), static_cast<std::int64_t>(s.window)}));
  return y.sizes().vec();
}

}  // namespace hrc::force_torque
