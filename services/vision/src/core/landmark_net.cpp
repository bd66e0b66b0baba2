// The only translation unit of the vision core that includes libtorch.
#include "landmark_net.hpp"

#include "hand_frame.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>

namespace hrc::vision {

namespace {

constexpr int kFormatVersion = 1;
namespace nn = torch::nn;

nn::Sequential make_net(const LandmarkNetSpec& s) {
  const auto k = static_cast<std::int64_t>(s.classes.size());
  if (k < 2) throw ModelError("a landmark model needs at least 2 classes, found " + std::to_string(k));
  if (s.arch == "mlp") {
    return nn::Sequential(nn::Flatten(), nn::Linear(63, 256), nn::ReLU(), nn::Dropout(0.3), nn::Linear(256, 128),
                          nn::ReLU(), nn::Dropout(0.3), nn::Linear(128, k));
  }
  if (s.arch == "cnn") {
    return nn::Sequential(nn::Conv1d(nn::Conv1dOptions(3, 32, 3).padding(1)), nn::BatchNorm1d(32), nn::ReLU(),
                          nn::Conv1d(nn::Conv1dOptions(32, 64, 3).padding(1)), nn::BatchNorm1d(64), nn::ReLU(),
                          nn::Flatten(), nn::Dropout(0.3), nn::Linear(64 * 21, 128), nn::ReLU(), nn::Dropout(0.3),
                          nn::Linear(128, k));
  }
  throw ModelError("unknown architecture '" + s.arch + "' (expected mlp or cnn)");
}

/// [N, 3, 21] tensor (coordinates as channels, keypoints as the sequence).
torch::Tensor to_input(const std::vector<HandLandmarks>& x, const std::vector<std::size_t>& idx) {
  torch::Tensor t = torch::empty({static_cast<std::int64_t>(idx.size()), 21, 3});
  auto acc = t.accessor<float, 3>();
  for (std::size_t i = 0; i < idx.size(); ++i) {
    for (std::int64_t p = 0; p < 21; ++p) {
      for (std::int64_t c = 0; c < 3; ++c) acc[static_cast<std::int64_t>(i)][p][c] = x[idx[i]][static_cast<std::size_t>(p)][static_cast<std::size_t>(c)];
    }
  }
  return t.permute({0, 2, 1}).contiguous();
}

/// Random in-plane rotation about (0.5, 0.5), isotropic scale and jitter.
torch::Tensor augment(torch::Tensor x, const LandmarkTrainConfig& cfg) {
  const auto n = x.size(0);
  if (cfg.rotate_deg > 0) {
    const auto a = (torch::rand({n}) * 2 - 1) * (cfg.rotate_deg * M_PI / 180.0);
    const auto c = torch::cos(a).view({n, 1}), s = torch::sin(a).view({n, 1});
    const auto px = x.select(1, 0) - 0.5, py = x.select(1, 1) - 0.5;
    const auto scale = (1.0 + 0.1 * (torch::rand({n, 1}) * 2 - 1));
    x = torch::stack({(c * px - s * py) * scale + 0.5, (s * px + c * py) * scale + 0.5, x.select(1, 2)}, 1);
  }
  if (cfg.noise > 0) x = x + cfg.noise * torch::randn_like(x);
  return x;
}

std::string shape_str(const std::vector<std::int64_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s + "]";
}

[[noreturn]] void field_error(const std::filesystem::path& f, const std::string& field, const std::string& expected,
                              const std::string& found) {
  throw ModelError("model file '" + f.string() + "': field '" + field + "': expected " + expected + ", found " + found);
}

LandmarkNetSpec parse_spec(const std::filesystem::path& f, const nlohmann::json& j, const std::string& format) {
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) field_error(f, key, "a value", "nothing (missing)");
    return j.at(key);
  };
  if (need("format") != format) field_error(f, "format", '"' + format + '"', j["format"].dump());
  if (need("version") != kFormatVersion) field_error(f, "version", std::to_string(kFormatVersion), j["version"].dump());
  const auto& in = need("input");
  if (in.value("points", 0) != 21 || in.value("dims", 0) != 3) field_error(f, "input", "{points: 21, dims: 3}", in.dump());
  LandmarkNetSpec s;
  s.transform = in.value("transform", std::string("none"));
  if (!known_hand_transform(s.transform)) field_error(f, "input.transform", "\"none\", \"palm\" or \"palm2d\"", '"' + s.transform + '"');
  s.format = format;
  s.arch = need("arch").get<std::string>();
  if (s.arch != "mlp" && s.arch != "cnn") field_error(f, "arch", "\"mlp\" or \"cnn\"", '"' + s.arch + '"');
  s.classes = need("classes").get<std::vector<std::string>>();
  s.thresholds = need("thresholds").get<std::vector<float>>();
  if (!s.thresholds.empty() && s.thresholds.size() != s.classes.size()) {
    field_error(f, "thresholds", std::to_string(s.classes.size()) + " values", std::to_string(s.thresholds.size()));
  }
  s.extra = j.value("extra", nlohmann::json::object());
  return s;
}

}  // namespace

struct LandmarkNet::Impl {
  LandmarkNetSpec spec;
  nn::Sequential net{nullptr};
};

LandmarkNet::LandmarkNet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LandmarkNet::LandmarkNet(LandmarkNet&&) noexcept = default;
LandmarkNet& LandmarkNet::operator=(LandmarkNet&&) noexcept = default;
LandmarkNet::~LandmarkNet() = default;

void set_torch_threads(int n) { torch::set_num_threads(n); }

std::vector<float> softmax(const std::vector<float>& logits) {
  std::vector<float> p(logits.size());
  if (logits.empty()) return p;
  const float m = *std::max_element(logits.begin(), logits.end());
  float sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += (p[i] = std::exp(logits[i] - m));
  for (auto& v : p) v /= sum;
  return p;
}

LandmarkNet LandmarkNet::create(const LandmarkNetSpec& spec, std::uint64_t seed) {
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->spec = spec;
  impl->net = make_net(spec);
  impl->net->eval();
  return LandmarkNet(std::move(impl));
}

LandmarkNet LandmarkNet::train(const LandmarkNetSpec& spec, const std::vector<HandLandmarks>& x,
                               const std::vector<std::size_t>& y, const LandmarkTrainConfig& cfg) {
  if (x.empty() || x.size() != y.size()) throw ModelError("training set is empty or labels do not match samples");
  if (!known_hand_transform(spec.transform)) throw ModelError("unknown hand transform '" + spec.transform + "'");
  torch::set_num_threads(cfg.threads);
  LandmarkNet model = create(spec, cfg.seed);
  auto& net = model.impl_->net;
  net->train();
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
  std::mt19937_64 rng(cfg.seed);
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    for (std::size_t b = 0; b < order.size(); b += cfg.batch) {
      const std::vector<std::size_t> idx(order.begin() + static_cast<std::ptrdiff_t>(b),
                                         order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), b + cfg.batch)));
      std::vector<std::int64_t> labels;
      for (auto i : idx) labels.push_back(static_cast<std::int64_t>(y[i]));
      opt.zero_grad();
      torch::Tensor input;
      if (spec.transform == "none") {
        input = augment(to_input(x, idx), cfg);
      } else {
        // The transform is rotation/scale invariant: jitter the keypoints, then transform them.
        std::normal_distribution<float> jitter(0.0f, static_cast<float>(cfg.noise));
        std::vector<HandLandmarks> batch;
        batch.reserve(idx.size());
        for (auto i : idx) {
          HandLandmarks h = x[i];
          if (cfg.noise > 0) for (auto& p : h) for (auto& v : p) v += jitter(rng);
          batch.push_back(transform_hand(h, spec.transform));
        }
        std::vector<std::size_t> all(batch.size());
        std::iota(all.begin(), all.end(), 0);
        input = to_input(batch, all);
      }
      auto loss = torch::nn::functional::cross_entropy(net->forward(input), torch::tensor(labels, torch::kLong));
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>() * static_cast<double>(idx.size());
    }
    if (cfg.verbose && (epoch % 10 == 9 || epoch == cfg.epochs - 1)) {
      std::fprintf(stderr, "epoch %d loss %.4f\n", epoch + 1, loss_sum / static_cast<double>(x.size()));
    }
  }
  net->eval();
  return model;
}

void LandmarkNet::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  const auto& s = impl_->spec;
  const nlohmann::json j{{"format", s.format}, {"version", kFormatVersion}, {"arch", s.arch},
                         {"input", {{"points", 21}, {"dims", 3}, {"transform", s.transform}}}, {"classes", s.classes},
                         {"thresholds", s.thresholds}, {"extra", s.extra}};
  std::ofstream meta(dir / "meta.json");
  if (!meta) throw ModelError("cannot write '" + (dir / "meta.json").string() + "'");
  meta << j.dump(2) << '\n';
  torch::save(impl_->net, (dir / "weights.pt").string());
}

LandmarkNet LandmarkNet::load(const std::filesystem::path& dir, const std::string& expected_format) {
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
  LandmarkNet model = create(parse_spec(meta_file, j, expected_format));
  if (!std::filesystem::exists(weights)) throw ModelError("model file '" + weights.string() + "' is missing");
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& p : model.impl_->net->named_parameters()) expected.emplace_back(p.key(), p.value().sizes().vec());
  try {
    torch::load(model.impl_->net, weights.string());
  } catch (const c10::Error& e) {
    throw ModelError("model file '" + weights.string() + "': cannot load weights for '" + model.spec().arch +
                     "': " + e.what_without_backtrace());
  }
  const auto loaded = model.impl_->net->named_parameters();
  for (const auto& [name, shape] : expected) {  // torch::load does not check shapes
    const auto* p = loaded.find(name);
    const auto found = p ? p->sizes().vec() : std::vector<std::int64_t>{};
    if (found != shape) {
      throw ModelError("model file '" + weights.string() + "': weights do not match architecture '" +
                       model.spec().arch + "' with " + std::to_string(model.spec().classes.size()) +
                       " classes: parameter '" + name + "' expected shape " + shape_str(shape) + ", found " +
                       shape_str(found));
    }
  }
  model.impl_->net->eval();
  return model;
}

std::vector<std::vector<float>> LandmarkNet::logits(const std::vector<HandLandmarks>& x) const {
  std::vector<std::vector<float>> out;
  if (x.empty()) return out;
  std::vector<std::size_t> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  torch::NoGradGuard guard;
  const auto& t = impl_->spec.transform;
  std::vector<HandLandmarks> tx;
  if (t != "none") {
    tx.reserve(x.size());
    for (const auto& h : x) tx.push_back(transform_hand(h, t));
  }
  const auto y = impl_->net->forward(to_input(t == "none" ? x : tx, idx)).contiguous();
  auto acc = y.accessor<float, 2>();
  for (std::int64_t i = 0; i < y.size(0); ++i) {
    std::vector<float> row(static_cast<std::size_t>(y.size(1)));
    for (std::int64_t c = 0; c < y.size(1); ++c) row[static_cast<std::size_t>(c)] = acc[i][c];
    out.push_back(std::move(row));
  }
  return out;
}

const LandmarkNetSpec& LandmarkNet::spec() const { return impl_->spec; }
LandmarkNetSpec& LandmarkNet::spec() { return impl_->spec; }

std::size_t LandmarkNet::parameter_count() const {
  std::size_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

std::vector<std::int64_t> LandmarkNet::output_shape(std::int64_t n) const {
  torch::NoGradGuard guard;
  return impl_->net->forward(torch::zeros({n, 3, 21})).sizes().vec();
}

}  // namespace hrc::vision
