// The only translation unit of the vision core that includes libtorch.
#include "landmark_net.hpp"

#include "hand_augment.hpp"
#include "hand_frame.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <random>

namespace hrc::vision {

namespace {

constexpr int kFormatVersion = 2;  // written for ensembles / extra features; 1 otherwise
namespace nn = torch::nn;

/// One network: trunk over the [N, 3, 21] keypoints; with extra features a head over
/// cat(trunk output, extra features). Without extra features the trunk is the whole network (the
/// version-1 layout, parameter names "0.weight", ...).
struct Member {
  std::string arch, transform, features;  // this network's input pipeline (members may differ)
  FeatureStats norm;                       // training statistics of its input (input_norm; empty = off)
  nn::Sequential trunk{nullptr};
  nn::Sequential head{nullptr};
  torch::Tensor forward(const torch::Tensor& pts, const torch::Tensor& extra) const {
    nn::Sequential t = trunk, h = head;  // holders share the module; forward() is not const
    if (!h) return t->forward(pts);
    return h->forward(torch::cat({t->forward(pts), extra}, 1));
  }
  std::vector<torch::Tensor> parameters() const {
    auto p = trunk->parameters();
    if (head) for (const auto& q : head->parameters()) p.push_back(q);
    return p;
  }
  void train(bool on) {
    trunk->train(on);
    if (head) head->train(on);
  }
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> shapes() const {
    std::vector<std::pair<std::string, std::vector<std::int64_t>>> out;
    for (const auto& p : trunk->named_parameters()) out.emplace_back((head ? "trunk." : "") + p.key(), p.value().sizes().vec());
    if (head) for (const auto& p : head->named_parameters()) out.emplace_back("head." + p.key(), p.value().sizes().vec());
    return out;
  }
};

Member make_net(const LandmarkNetSpec& s) {
  const auto k = static_cast<std::int64_t>(s.classes.size());
  if (k < 2) throw ModelError("a landmark model needs at least 2 classes, found " + std::to_string(k));
  if (!known_features(s.features)) throw ModelError("unknown input features '" + s.features + "' (expected xyz, xyz+dist, xyz+angles or xyz+dist+angles)");
  const auto e = static_cast<std::int64_t>(extra_feature_count(s.features));
  if (!known_hand_transform(s.transform)) throw ModelError("unknown hand transform '" + s.transform + "' (expected none, palm or palm2d)");
  Member m;
  m.arch = s.arch;
  m.transform = s.transform;
  m.features = s.features;
  if (s.arch == "mlp") {
    if (e == 0) {
      m.trunk = nn::Sequential(nn::Flatten(), nn::Linear(63, 256), nn::ReLU(), nn::Dropout(0.3), nn::Linear(256, 128),
                               nn::ReLU(), nn::Dropout(0.3), nn::Linear(128, k));
    } else {
      m.trunk = nn::Sequential(nn::Flatten());
      m.head = nn::Sequential(nn::Linear(63 + e, 256), nn::ReLU(), nn::Dropout(0.3), nn::Linear(256, 128), nn::ReLU(),
                              nn::Dropout(0.3), nn::Linear(128, k));
    }
    return m;
  }
  if (s.arch == "cnn") {
    if (e == 0) {
      m.trunk = nn::Sequential(nn::Conv1d(nn::Conv1dOptions(3, 32, 3).padding(1)), nn::BatchNorm1d(32), nn::ReLU(),
                               nn::Conv1d(nn::Conv1dOptions(32, 64, 3).padding(1)), nn::BatchNorm1d(64), nn::ReLU(),
                               nn::Flatten(), nn::Dropout(0.3), nn::Linear(64 * 21, 128), nn::ReLU(), nn::Dropout(0.3),
                               nn::Linear(128, k));
    } else {
      m.trunk = nn::Sequential(nn::Conv1d(nn::Conv1dOptions(3, 32, 3).padding(1)), nn::BatchNorm1d(32), nn::ReLU(),
                               nn::Conv1d(nn::Conv1dOptions(32, 64, 3).padding(1)), nn::BatchNorm1d(64), nn::ReLU(),
                               nn::Flatten());
      m.head = nn::Sequential(nn::Dropout(0.3), nn::Linear(64 * 21 + e, 128), nn::ReLU(), nn::Dropout(0.3),
                              nn::Linear(128, k));
    }
    return m;
  }
  throw ModelError("unknown architecture '" + s.arch + "' (expected mlp or cnn)");
}

/// Transformed hands -> ([N, 3, 21] keypoints, [N, E] extra features or undefined).
std::pair<torch::Tensor, torch::Tensor> make_inputs(const std::vector<HandLandmarks>& x, const std::string& features);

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

std::pair<torch::Tensor, torch::Tensor> make_inputs(const std::vector<HandLandmarks>& x, const std::string& features) {
  std::vector<std::size_t> all(x.size());
  std::iota(all.begin(), all.end(), 0);
  const auto e = static_cast<std::int64_t>(extra_feature_count(features));
  torch::Tensor extra;
  if (e > 0) {
    extra = torch::empty({static_cast<std::int64_t>(x.size()), e});
    auto acc = extra.accessor<float, 2>();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto f = extra_features(x[i], features);
      for (std::int64_t c = 0; c < e; ++c) acc[static_cast<std::int64_t>(i)][c] = f[static_cast<std::size_t>(c)];
    }
  }
  return {to_input(x, all), extra};
}

/// The 63 coordinates of a hand, feature index = point * 3 + coordinate (the InputNorm layout).
std::vector<float> flat(const HandLandmarks& h) {
  std::vector<float> f;
  f.reserve(63);
  for (const auto& p : h) f.insert(f.end(), p.begin(), p.end());
  return f;
}

HandLandmarks unflat(const std::vector<float>& f) {
  HandLandmarks h{};
  for (std::size_t p = 0; p < 21; ++p)
    for (std::size_t c = 0; c < 3; ++c) h[p][c] = f[p * 3 + c];
  return h;
}

/// Per-session shift and scale of the [N, 3, 21] network input, computed on the un-augmented
/// transformed frames of each session; `pooled` = the statistics of all frames (the model's prior).
struct SessionNormTensors {
  torch::Tensor shift, scale;            // [G, 3, 21]
  std::vector<std::int64_t> group;       // row of every frame
  FeatureStats pooled;
};

SessionNormTensors session_norm_tensors(const LandmarkNetSpec& spec, const std::vector<HandLandmarks>& x,
                                        const std::vector<int>& session) {
  std::map<int, std::vector<std::vector<float>>> by_session;
  std::vector<std::vector<float>> all;
  all.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    all.push_back(flat(transform_hand(x[i], spec.transform)));
    by_session[session[i]].push_back(all.back());
  }
  SessionNormTensors t;
  t.pooled = feature_stats(all);
  const auto g = static_cast<std::int64_t>(by_session.size());
  t.shift = torch::empty({g, 63});
  t.scale = torch::ones({g, 63});
  std::map<int, std::int64_t> row;
  for (const auto& [s, rows] : by_session) {
    const auto r = static_cast<std::int64_t>(row.size());
    row[s] = r;
    const auto st = feature_stats(rows);
    for (std::int64_t f = 0; f < 63; ++f) {
      const auto k = static_cast<std::size_t>(f);
      t.shift[r][f] = st.mean[k];
      if (spec.input_norm == InputNormMode::standard) t.scale[r][f] = 1.0 / std::sqrt(st.var[k] + InputNorm::kDefaultEps);
    }
  }
  t.shift = t.shift.view({g, 21, 3}).permute({0, 2, 1}).contiguous();
  t.scale = t.scale.view({g, 21, 3}).permute({0, 2, 1}).contiguous();
  for (auto s : session) t.group.push_back(row[s]);
  return t;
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
  if (need("version") != 1 && j["version"] != kFormatVersion) field_error(f, "version", "1 or " + std::to_string(kFormatVersion), j["version"].dump());
  const auto& in = need("input");
  if (in.value("points", 0) != 21 || in.value("dims", 0) != 3) field_error(f, "input", "{points: 21, dims: 3}", in.dump());
  LandmarkNetSpec s;
  s.transform = in.value("transform", std::string("none"));
  if (!known_hand_transform(s.transform)) field_error(f, "input.transform", "\"none\", \"palm\" or \"palm2d\"", '"' + s.transform + '"');
  s.features = in.value("features", std::string("xyz"));
  if (!known_features(s.features)) field_error(f, "input.features", "\"xyz\", \"xyz+dist\", \"xyz+angles\" or \"xyz+dist+angles\"", '"' + s.features + '"');
  s.format = format;
  s.arch = need("arch").get<std::string>();
  if (s.arch != "mlp" && s.arch != "cnn") field_error(f, "arch", "\"mlp\" or \"cnn\"", '"' + s.arch + '"');
  s.classes = need("classes").get<std::vector<std::string>>();
  s.thresholds = need("thresholds").get<std::vector<float>>();
  if (!s.thresholds.empty() && s.thresholds.size() != s.classes.size()) {
    field_error(f, "thresholds", std::to_string(s.classes.size()) + " values", std::to_string(s.thresholds.size()));
  }
  if (j.contains("thresholds_window")) {
    const auto& w = j["thresholds_window"];
    if (!w.is_number_unsigned() || w.get<std::size_t>() < 1 || w.get<std::size_t>() > kMaxThresholdsWindow) {
      field_error(f, "thresholds_window", "a whole number of frames in 1.." + std::to_string(kMaxThresholdsWindow),
                  w.dump());
    }
    s.thresholds_window = w.get<std::size_t>();
  }
  if (j.contains("thresholds_window_alpha")) {
    const auto& a = j["thresholds_window_alpha"];
    if (!a.is_number() || !(a.get<double>() > 0.0 && a.get<double>() <= 1.0)) {
      field_error(f, "thresholds_window_alpha", "a number in (0, 1] (exponential window)", a.dump());
    }
    s.thresholds_window_alpha = a.get<double>();
  }
  s.extra = j.value("extra", nlohmann::json::object());
  return s;
}

/// meta.json input_norm (absent = off): {mode, prior_weight, prior: [{mean, var} per member]}; sets
/// spec.input_norm / norm_prior and returns each member's prior (empty when off).
std::vector<FeatureStats> parse_input_norm(const std::filesystem::path& f, const nlohmann::json& j, LandmarkNetSpec& s,
                                           const std::vector<std::string>& member_features) {
  if (!j.contains("input_norm")) return {};
  const auto& n = j["input_norm"];
  if (!n.is_object()) field_error(f, "input_norm", "an object {mode, prior_weight, prior}", n.dump());
  const auto mode = n.value("mode", nlohmann::json());
  const std::string allowed = "\"off\", \"centre\" or \"standard\"";
  if (!mode.is_string()) field_error(f, "input_norm.mode", allowed, mode.dump());
  try {
    s.input_norm = parse_input_norm_mode(mode.get<std::string>(), "input_norm.mode");
  } catch (const std::invalid_argument&) {
    field_error(f, "input_norm.mode", allowed, mode.dump());
  }
  if (s.input_norm == InputNormMode::off) return {};
  const auto w = n.value("prior_weight", nlohmann::json());
  if (!w.is_number() || !(w.get<double>() >= 0.0) || !std::isfinite(w.get<double>())) {
    field_error(f, "input_norm.prior_weight", "a number of frames >= 0", w.dump());
  }
  s.norm_prior = w.get<double>();
  for (std::size_t m = 0; m < member_features.size(); ++m) {
    if (member_features[m] != "xyz") field_error(f, "input_norm", "xyz features for every member", "member " + std::to_string(m) + " with '" + member_features[m] + "'");
  }
  const auto prior = n.value("prior", nlohmann::json());
  if (!prior.is_array() || prior.size() != member_features.size()) {
    field_error(f, "input_norm.prior", std::to_string(member_features.size()) + " entries {mean, var} (one per member)", prior.dump().substr(0, 80));
  }
  std::vector<FeatureStats> out;
  for (std::size_t m = 0; m < prior.size(); ++m) {
    FeatureStats st;
    for (const char* key : {"mean", "var"}) {
      const std::string field = "input_norm.prior[" + std::to_string(m) + "]." + key;
      const auto v = prior[m].is_object() ? prior[m].value(key, nlohmann::json()) : nlohmann::json();
      bool ok = v.is_array() && v.size() == 63;
      for (std::size_t i = 0; ok && i < v.size(); ++i) {
        ok = v[i].is_number() && std::isfinite(v[i].get<double>()) && (key[0] == 'm' || v[i].get<double>() >= 0.0);
      }
      if (!ok) field_error(f, field, std::string("63 finite numbers") + (key[0] == 'v' ? " >= 0" : ""), v.dump().substr(0, 80));
      (key[0] == 'm' ? st.mean : st.var) = v.get<std::vector<double>>();
    }
    out.push_back(std::move(st));
  }
  return out;
}

}  // namespace

struct LandmarkNet::Impl {
  LandmarkNetSpec spec;
  std::vector<Member> members;
  /// [N, K] output of member m on transformed hands.
  torch::Tensor forward(std::size_t m, const std::pair<torch::Tensor, torch::Tensor>& in) const {
    return members[m].forward(in.first, in.second);
  }
};

namespace {

std::vector<std::string> member_files(std::size_t k) {
  if (k <= 1) return {"weights.pt"};
  std::vector<std::string> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back("member_" + std::to_string(i) + ".pt");
  return f;
}

void save_member(const Member& m, const std::filesystem::path& file) {
  if (!m.head) {
    torch::save(m.trunk, file.string());
    return;
  }
  torch::serialize::OutputArchive ar, t, h;
  m.trunk->save(t);
  m.head->save(h);
  ar.write("trunk", t);
  ar.write("head", h);
  ar.save_to(file.string());
}

void load_member(Member& m, const std::filesystem::path& file, const LandmarkNetSpec& spec) {  // spec: this member's
  if (!std::filesystem::exists(file)) throw ModelError("model file '" + file.string() + "' is missing");
  const auto expected = m.shapes();
  try {
    if (!m.head) {
      torch::load(m.trunk, file.string());
    } else {
      torch::serialize::InputArchive ar, t, h;
      ar.load_from(file.string());
      ar.read("trunk", t);
      ar.read("head", h);
      m.trunk->load(t);
      m.head->load(h);
    }
  } catch (const c10::Error& e) {
    throw ModelError("model file '" + file.string() + "': cannot load weights for '" + spec.arch + "' with features '" +
                     spec.features + "': " + e.what_without_backtrace());
  }
  const auto loaded = m.shapes();
  for (const auto& [name, shape] : expected) {  // torch::load does not check shapes
    std::vector<std::int64_t> found;
    for (const auto& [n2, s2] : loaded) if (n2 == name) found = s2;
    if (found != shape) {
      throw ModelError("model file '" + file.string() + "': weights do not match architecture '" + spec.arch +
                       "' with " + std::to_string(spec.classes.size()) + " classes: parameter '" + name +
                       "' expected shape " + shape_str(shape) + ", found " + shape_str(found));
    }
  }
  m.train(false);
}

}  // namespace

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

std::vector<float> ensemble_logits(const std::vector<std::vector<float>>& rows) {
  if (rows.empty()) return {};
  std::vector<double> mean(rows.front().size(), 0.0);
  for (const auto& r : rows) {
    if (r.size() != mean.size()) throw ModelError("ensemble members disagree on the number of classes");
    const auto p = softmax(r);
    for (std::size_t c = 0; c < p.size(); ++c) mean[c] += p[c] / static_cast<double>(rows.size());
  }
  std::vector<float> out(mean.size());
  for (std::size_t c = 0; c < mean.size(); ++c) out[c] = static_cast<float>(std::log(std::max(mean[c], 1e-30)));
  return out;
}

LandmarkNet LandmarkNet::create(const LandmarkNetSpec& spec, std::uint64_t seed) {
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->spec = spec;
  impl->members.push_back(make_net(spec));
  impl->members.back().train(false);
  return LandmarkNet(std::move(impl));
}

LandmarkNet LandmarkNet::train(const LandmarkNetSpec& spec, const std::vector<HandLandmarks>& x,
                               const std::vector<std::size_t>& y, const LandmarkTrainConfig& cfg,
                               const std::vector<int>& session) {
  if (x.empty() || x.size() != y.size()) throw ModelError("training set is empty or labels do not match samples");
  if (!known_hand_transform(spec.transform)) throw ModelError("unknown hand transform '" + spec.transform + "'");
  if (cfg.ensemble < 1) throw ModelError("ensemble size must be at least 1");
  const bool norm = spec.input_norm != InputNormMode::off;
  SessionNormTensors nt;
  if (norm) {
    if (spec.features != "xyz") {
      throw ModelError("input normalisation '" + to_string(spec.input_norm) + "' needs xyz features, found '" + spec.features + "'");
    }
    if (!(spec.norm_prior >= 0.0) || !std::isfinite(spec.norm_prior)) {
      throw ModelError("input normalisation prior weight " + std::to_string(spec.norm_prior) + ": expected a number of frames >= 0");
    }
    if (session.size() != x.size()) throw ModelError("input normalisation needs the session of every training frame");
    nt = session_norm_tensors(spec, x, session);
  }
  torch::set_num_threads(cfg.threads);
  std::vector<LandmarkNet> parts;
  HandAugment aug;
  aug.finger = cfg.finger;
  aug.depth = cfg.depth;
  aug.bend = cfg.bend;
  aug.rotate = cfg.rotate3d_deg;
  aug.scale = cfg.scale;
  aug.noise = cfg.noise;
  const bool legacy_aug = spec.transform == "none" && spec.features == "xyz" && cfg.finger <= 0 && cfg.bend <= 0 && cfg.depth <= 0 &&
                          cfg.rotate3d_deg <= 0 && cfg.scale <= 0;
  const double eps = cfg.label_smoothing;
  for (int member = 0; member < cfg.ensemble; ++member) {
    const std::uint64_t seed = cfg.seed + static_cast<std::uint64_t>(member);
    LandmarkNet model = create(spec, seed);
    auto& net = model.impl_->members.front();
    net.train(true);
    torch::optim::AdamW opt(net.parameters(), torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
    std::mt19937_64 rng(seed);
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
        std::pair<torch::Tensor, torch::Tensor> input;
        if (legacy_aug) {
          input.first = augment(to_input(x, idx), cfg);
        } else {
          // augment the keypoints, then transform them and compute the features
          std::vector<HandLandmarks> batch;
          batch.reserve(idx.size());
          for (auto i : idx) batch.push_back(transform_hand(aug.active() ? augment_hand(x[i], aug, rng) : x[i], spec.transform));
          input = make_inputs(batch, spec.features);
        }
        if (norm) {  // each frame by its own session's statistics
          std::vector<std::int64_t> g;
          for (auto i : idx) g.push_back(nt.group[i]);
          const auto rows = torch::tensor(g, torch::kLong);
          input.first = (input.first - nt.shift.index_select(0, rows)) * nt.scale.index_select(0, rows);
        }
        const auto out = net.forward(input.first, input.second);
        const auto target = torch::tensor(labels, torch::kLong);
        torch::Tensor loss;
        if (eps > 0) {
          const auto logp = torch::log_softmax(out, 1);
          loss = (1 - eps) * torch::nll_loss(logp, target) - eps * logp.mean(1).mean();
        } else {
          loss = torch::nn::functional::cross_entropy(out, target);
        }
        loss.backward();
        opt.step();
        loss_sum += loss.item<double>() * static_cast<double>(idx.size());
      }
      if (cfg.verbose && (epoch % 10 == 9 || epoch == cfg.epochs - 1)) {
        std::fprintf(stderr, "member %d epoch %d loss %.4f\n", member, epoch + 1, loss_sum / static_cast<double>(x.size()));
      }
    }
    net.train(false);
    net.norm = nt.pooled;
    parts.push_back(std::move(model));
  }
  return parts.size() == 1 ? std::move(parts.front()) : combine(std::move(parts));
}

LandmarkNet LandmarkNet::combine(std::vector<LandmarkNet> parts) {
  if (parts.empty()) throw ModelError("nothing to combine");
  auto impl = std::make_unique<Impl>();
  impl->spec = parts.front().spec();
  const auto& s = impl->spec;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto& o = parts[i].spec();
    auto differs = [&](const std::string& what, const std::string& a, const std::string& b) {
      throw ModelError("cannot combine model " + std::to_string(i) + ": " + what + " '" + b + "' differs from '" + a + "'");
    };
    if (o.format != s.format) differs("format", s.format, o.format);
    if (o.classes != s.classes) {
      nlohmann::json a = s.classes, b = o.classes;
      differs("classes", a.dump(), b.dump());
    }
    if (o.input_norm != s.input_norm) differs("input_norm", to_string(s.input_norm), to_string(o.input_norm));
    if (s.input_norm != InputNormMode::off && o.norm_prior != s.norm_prior) {
      differs("input_norm prior weight", std::to_string(s.norm_prior), std::to_string(o.norm_prior));
    }
    for (auto& m : parts[i].impl_->members) impl->members.push_back(std::move(m));
  }
  return LandmarkNet(std::move(impl));
}

void LandmarkNet::save(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir);
  const auto& s = impl_->spec;
  const auto files = member_files(impl_->members.size());
  const auto& m0 = impl_->members.front();
  const bool v1 = impl_->members.size() == 1 && m0.features == "xyz" && s.input_norm == InputNormMode::off;
  // JSON has no infinities: a threshold of -inf (a class never confirmed on the calibration set)
  // is stored as the lowest float, which accepts every arg-max the same way
  std::vector<float> thresholds = s.thresholds;
  for (auto& t : thresholds)
    if (!std::isfinite(t)) t = t > 0 ? std::numeric_limits<float>::max() : std::numeric_limits<float>::lowest();
  nlohmann::json j{{"format", s.format}, {"version", v1 ? 1 : kFormatVersion}, {"arch", m0.arch},
                   {"input", {{"points", 21}, {"dims", 3}, {"transform", m0.transform}, {"features", m0.features}}},
                   {"classes", s.classes}, {"thresholds", thresholds},
                   {"thresholds_window", s.thresholds_window}, {"extra", s.extra}};
  if (s.thresholds_window_alpha > 0.0) j["thresholds_window_alpha"] = s.thresholds_window_alpha;  // absent = box
  if (impl_->members.size() > 1) {
    j["members"] = nlohmann::json::array();
    for (std::size_t m = 0; m < files.size(); ++m) {
      const auto& mm = impl_->members[m];
      j["members"].push_back({{"file", files[m]}, {"arch", mm.arch}, {"transform", mm.transform}, {"features", mm.features}});
    }
  }
  if (s.input_norm != InputNormMode::off) {  // absent = off (older models)
    auto prior = nlohmann::json::array();
    for (const auto& mm : impl_->members) prior.push_back({{"mean", mm.norm.mean}, {"var", mm.norm.var}});
    j["input_norm"] = {{"mode", to_string(s.input_norm)}, {"prior_weight", s.norm_prior}, {"prior", prior}};
  }
  for (std::size_t m = 0; m < files.size(); ++m) save_member(impl_->members[m], dir / files[m]);
  std::ofstream meta(dir / "meta.json");
  if (!meta) throw ModelError("cannot write '" + (dir / "meta.json").string() + "'");
  meta << j.dump(2) << '\n';
}

LandmarkNet LandmarkNet::load(const std::filesystem::path& dir, const std::string& expected_format) {
  const auto meta_file = dir / "meta.json";
  if (!std::filesystem::is_directory(dir)) throw ModelError("model directory '" + dir.string() + "' does not exist");
  std::ifstream in(meta_file);
  if (!in) throw ModelError("model file '" + meta_file.string() + "' is missing");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ModelError("model file '" + meta_file.string() + "' is not valid JSON: " + e.what());
  }
  auto spec = parse_spec(meta_file, j, expected_format);
  // members: absent = one network in weights.pt; else a list of file names (same pipeline as the
  // top level) or of {file, arch, transform, features} (absent fields = the top level's)
  std::vector<std::pair<std::string, LandmarkNetSpec>> members{{"weights.pt", spec}};
  if (j.contains("members")) {
    const auto& m = j["members"];
    if (!m.is_array() || m.empty()) field_error(meta_file, "members", "a non-empty list", m.dump());
    members.clear();
    for (std::size_t i = 0; i < m.size(); ++i) {
      const std::string key = "members[" + std::to_string(i) + "]";
      LandmarkNetSpec ms = spec;
      std::string file;
      if (m[i].is_string()) {
        file = m[i].get<std::string>();
      } else if (m[i].is_object() && m[i].contains("file") && m[i]["file"].is_string()) {
        file = m[i]["file"].get<std::string>();
        try {
          ms.arch = m[i].value("arch", spec.arch);
          ms.transform = m[i].value("transform", spec.transform);
          ms.features = m[i].value("features", spec.features);
        } catch (const nlohmann::json::exception&) {
          field_error(meta_file, key, "string fields arch, transform, features", m[i].dump());
        }
      } else {
        field_error(meta_file, key, "a file name or {file, arch, transform, features}", m[i].dump());
      }
      if (file.empty() || file.find('/') != std::string::npos) field_error(meta_file, key + ".file", "a file name in the model directory", '"' + file + '"');
      if (ms.arch != "mlp" && ms.arch != "cnn") field_error(meta_file, key + ".arch", "\"mlp\" or \"cnn\"", '"' + ms.arch + '"');
      if (!known_hand_transform(ms.transform)) field_error(meta_file, key + ".transform", "\"none\", \"palm\" or \"palm2d\"", '"' + ms.transform + '"');
      if (!known_features(ms.features)) field_error(meta_file, key + ".features", "\"xyz\", \"xyz+dist\", \"xyz+angles\" or \"xyz+dist+angles\"", '"' + ms.features + '"');
      members.emplace_back(file, ms);
    }
  }
  std::vector<std::string> features;
  for (const auto& m : members) features.push_back(m.second.features);
  const auto priors = parse_input_norm(meta_file, j, spec, features);
  auto impl = std::make_unique<Impl>();
  impl->spec = spec;
  torch::manual_seed(1);
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& [file, ms] = members[i];
    impl->members.push_back(make_net(ms));
    load_member(impl->members.back(), dir / file, ms);
    if (!priors.empty()) impl->members.back().norm = priors[i];
  }
  return LandmarkNet(std::move(impl));
}

LandmarkNet::NormState LandmarkNet::norm_state(std::optional<double> prior_weight) const {
  NormState state;
  if (!normalises()) return state;
  for (const auto& m : impl_->members) state.emplace_back(spec().input_norm, m.norm, prior_weight.value_or(spec().norm_prior));
  return state;
}

LandmarkNet::NormState LandmarkNet::session_state(const std::vector<HandLandmarks>& x) const {
  auto state = norm_state(0.0);
  for (std::size_t m = 0; m < state.size(); ++m)
    for (const auto& h : x) state[m].update(flat(transform_hand(h, impl_->members[m].transform)));
  return state;
}

std::vector<std::vector<float>> LandmarkNet::logits(const std::vector<HandLandmarks>& x) const {
  if (!normalises()) return logits_impl(x, nullptr, false);
  auto state = norm_state();
  return logits_impl(x, &state, false);
}

std::vector<std::vector<float>> LandmarkNet::logits(const std::vector<HandLandmarks>& x, NormState& state, bool update) const {
  if (!normalises()) return logits_impl(x, nullptr, false);
  if (state.size() != impl_->members.size()) {
    throw ModelError("input normalisation state has " + std::to_string(state.size()) + " entries for " +
                     std::to_string(impl_->members.size()) + " members (use norm_state())");
  }
  return logits_impl(x, &state, update);
}

std::vector<std::vector<float>> LandmarkNet::logits_impl(const std::vector<HandLandmarks>& x, NormState* state,
                                                         bool update) const {
  std::vector<std::vector<float>> out;
  if (x.empty()) return out;
  torch::NoGradGuard guard;
  // inputs per (transform, features) pipeline, shared by the members that use it (per member when
  // normalising: each member has its own statistics)
  std::map<std::string, std::pair<torch::Tensor, torch::Tensor>> inputs;
  auto input_of = [&](std::size_t mi) -> const std::pair<torch::Tensor, torch::Tensor>& {
    const auto& m = impl_->members[mi];
    const auto key = state ? std::to_string(mi) : m.transform + "|" + m.features;
    auto it = inputs.find(key);
    if (it != inputs.end()) return it->second;
    std::vector<HandLandmarks> tx;
    tx.reserve(x.size());
    for (const auto& h : x) {
      tx.push_back(m.transform == "none" ? h : transform_hand(h, m.transform));
      if (!state) continue;
      auto& norm = (*state)[mi];
      const auto f = flat(tx.back());
      if (update) norm.update(f);
      tx.back() = unflat(norm.apply(f));
    }
    return inputs.emplace(key, make_inputs(tx, m.features)).first->second;
  };
  torch::Tensor y;
  const auto k = impl_->members.size();
  if (k == 1) {
    y = impl_->forward(0, input_of(0)).contiguous();
  } else {  // log of the mean softmax over the members
    std::vector<torch::Tensor> lp;
    for (std::size_t m = 0; m < k; ++m) lp.push_back(torch::log_softmax(impl_->forward(m, input_of(m)), 1));
    y = (torch::logsumexp(torch::stack(lp, 0), 0) - std::log(static_cast<double>(k))).contiguous();
  }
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
std::size_t LandmarkNet::members() const { return impl_->members.size(); }
std::string LandmarkNet::member_pipeline(std::size_t i) const {
  const auto& m = impl_->members.at(i);
  return m.arch + "/" + m.transform + "/" + m.features;
}

std::size_t LandmarkNet::parameter_count() const {
  std::size_t n = 0;
  for (const auto& m : impl_->members)
    for (const auto& p : m.parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

std::vector<std::int64_t> LandmarkNet::output_shape(std::int64_t n) const {
  torch::NoGradGuard guard;
  const auto e = static_cast<std::int64_t>(extra_feature_count(impl_->members.front().features));
  return impl_->members.front().forward(torch::zeros({n, 3, 21}), e > 0 ? torch::zeros({n, e}) : torch::Tensor()).sizes().vec();
}

}  // namespace hrc::vision
