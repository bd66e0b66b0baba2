// The only translation unit of the collaboration service that includes libtorch.
#include "learned/motion_embedding.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace hrc::collaboration {

namespace {

namespace nn = torch::nn;
constexpr double kPi = 3.14159265358979323846;
constexpr int kChannels = 9;

/// Frames of one training sequence that lie between two consecutive action points, with their
/// phase on that repetition cycle.
struct Labelled {
  const EmbeddingSequence* seq;
  std::vector<std::pair<std::size_t, double>> frames;  // (frame index, phase in [0, 1))
  std::vector<std::size_t> intervals;                  // j: [AP_j, AP_{j+1}) is a cycle
};

Labelled label(const EmbeddingSequence& s, double max_interval_s) {
  Labelled l{&s, {}, {}};
  const auto& ap = s.action_points;
  const auto& fr = s.clip->frames;
  for (std::size_t j = 0; j + 1 < ap.size(); ++j) {
    const double len = ap[j + 1] - ap[j];
    if (!(len > 0.2 && len <= max_interval_s)) continue;
    l.intervals.push_back(j);
    auto it = std::lower_bound(fr.begin(), fr.end(), ap[j], [](const MotionFrame& f, double t) { return f.t < t; });
    for (; it != fr.end() && it->t < ap[j + 1]; ++it)
      l.frames.emplace_back(static_cast<std::size_t>(it - fr.begin()), (it->t - ap[j]) / len);
  }
  return l;
}

/// Random variation of one window: rotation about the vertical, amplitude, per-hand offset.
struct Augment {
  double c{1}, s{0}, gain{1};
  Eigen::Vector3d off_l{Eigen::Vector3d::Zero()}, off_r{Eigen::Vector3d::Zero()};
};

Augment draw(const EmbeddingConfig& cfg, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Augment a;
  const double th = u(rng) * cfg.aug_rotate_deg * kPi / 180.0;
  a.c = std::cos(th);
  a.s = std::sin(th);
  a.gain = 1.0 + u(rng) * cfg.aug_scale;
  for (int k = 0; k < 3; ++k) {
    a.off_l[k] = u(rng) * cfg.aug_offset_m;
    a.off_r[k] = u(rng) * cfg.aug_offset_m;
  }
  return a;
}

}  // namespace

struct MotionEmbedding::Impl {
  EmbeddingConfig cfg;
  EmbeddingTrainLog log;
  std::vector<float> mean, sd;  // per channel, of the labelled training frames
  nn::Sequential net{nullptr};

  /// Writes the normalised, flattened window ending at frame i of clip into dst (window x 9 floats).
  void fill(const MotionClip& clip, std::size_t i, const Augment& a, float* dst) const {
    const auto w = static_cast<std::size_t>(cfg.window);
    for (std::size_t k = 0; k < w; ++k) {
      const std::size_t src = i + 1 >= w - k ? i + 1 - (w - k) : 0;
      const Vec9& v = clip.frames[src].v;
      for (int p = 0; p < 3; ++p) {  // head deviation, left hand, right hand: rotate, scale, offset
        Eigen::Vector3d x = v.segment<3>(3 * p);
        x = Eigen::Vector3d(a.c * x[0] + a.s * x[2], x[1], -a.s * x[0] + a.c * x[2]) * a.gain;
        if (p == 1) x += a.off_l;
        if (p == 2) x += a.off_r;
        for (int d = 0; d < 3; ++d) {
          const int ch = 3 * p + d;
          dst[k * kChannels + static_cast<std::size_t>(ch)] = (static_cast<float>(x[d]) - mean[ch]) / sd[ch];
        }
      }
    }
  }
};

Status validate(const EmbeddingConfig& c) {
  auto bad = [](const std::string& f, const std::string& range) {
    return make_error(ErrorCode::InvalidArgument, "embedding: " + f + " must be in " + range);
  };
  if (c.window < 4 || c.window > 90) return bad("window", "[4, 90]");
  if (c.hidden < 8 || c.hidden > 1024) return bad("hidden", "[8, 1024]");
  if (c.epochs < 1 || c.epochs > 1000) return bad("epochs", "[1, 1000]");
  if (c.batches < 1 || c.batches > 100000) return bad("batches", "[1, 100000]");
  if (c.batch < 8 || c.batch > 8192) return bad("batch", "[8, 8192]");
  if (!(c.lr > 0.0 && c.lr <= 1.0)) return bad("lr", "(0, 1]");
  if (!(c.margin > 0.0 && c.margin <= 10.0)) return bad("margin", "(0, 10]");
  for (const auto& [name, v] : {std::pair{"same_sequence", c.same_sequence}, std::pair{"other_gesture", c.other_gesture},
                                std::pair{"near_phase", c.near_phase}})
    if (!(v >= 0.0 && v <= 1.0)) return bad(name, "[0, 1]");
  if (c.same_sequence + c.other_gesture > 1.0) return bad("same_sequence + other_gesture", "[0, 1]");
  if (!(c.max_interval_s > 0.2)) return bad("max_interval_s", "(0.2, inf)");
  if (!(c.aug_scale >= 0.0 && c.aug_scale <= 0.9)) return bad("aug_scale", "[0, 0.9]");
  if (!(c.aug_rotate_deg >= 0.0 && c.aug_rotate_deg <= 180.0)) return bad("aug_rotate_deg", "[0, 180]");
  if (!(c.aug_offset_m >= 0.0 && c.aug_offset_m <= 1.0)) return bad("aug_offset_m", "[0, 1]");
  if (c.threads < 1 || c.threads > 64) return bad("threads", "[1, 64]");
  return {};
}

MotionEmbedding::MotionEmbedding(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MotionEmbedding::~MotionEmbedding() = default;
const EmbeddingConfig& MotionEmbedding::config() const { return impl_->cfg; }
const EmbeddingTrainLog& MotionEmbedding::log() const { return impl_->log; }

namespace {

/// The labelled frames of a data set, grouped by gesture.
struct LabelledSet {
  std::vector<Labelled> seqs;
  std::map<int, std::vector<std::size_t>> by_gesture;  // gesture -> indices into seqs
  std::size_t frames{0};
};

Result<LabelledSet> label_all(const std::vector<EmbeddingSequence>& data, double max_interval_s) {
  LabelledSet set;
  for (const auto& s : data) {
    if (!s.clip) return make_error(ErrorCode::InvalidArgument, "embedding: a training sequence has no clip");
    auto l = label(s, max_interval_s);
    if (l.frames.empty()) continue;
    set.frames += l.frames.size();
    set.by_gesture[s.gesture].push_back(set.seqs.size());
    set.seqs.push_back(std::move(l));
  }
  if (set.by_gesture.size() < 2)
    return make_error(ErrorCode::InvalidArgument,
                      "embedding: needs sequences of at least 2 gestures with 2 action points at most " +
                          std::to_string(max_interval_s) + " s apart (found " + std::to_string(set.by_gesture.size()) + ")");
  return set;
}

/// One batch of anchor / partner windows: partners from the anchor's sequence, from the same
/// gesture of another person, or from another gesture (EmbeddingConfig's shares), and for a share
/// of the same-gesture ones at nearly the anchor's phase.
struct Batch {
  std::vector<float> xa, xb, same, target;
};

class PairSampler {
 public:
  PairSampler(const LabelledSet& set, const EmbeddingConfig& cfg, std::uint64_t seed) : set_(set), cfg_(cfg), rng_(seed) {}
  /// Anchors from seqs[index] with probability share (few-shot adaptation to one user).
  void focus(std::size_t index, double share) { focus_ = index; focus_share_ = share; }

  void sample(const std::function<void(const MotionClip&, std::size_t, const Augment&, float*)>& fill, bool augment,
              Batch& b) {
    const auto n = static_cast<std::size_t>(cfg_.batch), fw = static_cast<std::size_t>(cfg_.window * kChannels);
    b.xa.resize(n * fw);
    b.xb.resize(n * fw);
    b.same.resize(n);
    b.target.resize(n);
    const auto& seqs = set_.seqs;
    for (std::size_t k = 0; k < n; ++k) {
      const Labelled& la = seqs[anchor_sequence()];
      const auto [ia, pa] = la.frames[pick(la.frames.size())];
      const double r = u01_(rng_);
      const Labelled* lb = &la;
      bool same_gesture = true;
      if (r >= cfg_.same_sequence && r < cfg_.same_sequence + cfg_.other_gesture) {
        same_gesture = false;
        do lb = &seqs[pick(seqs.size())]; while (lb->seq->gesture == la.seq->gesture);
      } else if (r >= cfg_.same_sequence) {  // same gesture, another person if there is one
        const auto& g = set_.by_gesture.at(la.seq->gesture);
        for (int tries = 0; tries < 8; ++tries) {
          lb = &seqs[g[pick(g.size())]];
          if (lb->seq->person != la.seq->person) break;
        }
      }
      std::size_t ib;
      double pb;
      if (same_gesture && u01_(rng_) < cfg_.near_phase) {
        double ph = pa + (u01_(rng_) - 0.5) * 0.2;
        ph -= std::floor(ph);
        std::tie(ib, pb) = at_phase(*lb, ph);
      } else {
        std::tie(ib, pb) = lb->frames[pick(lb->frames.size())];
      }
      fill(*la.seq->clip, ia, augment ? draw(cfg_, rng_) : Augment{}, &b.xa[k * fw]);
      fill(*lb->seq->clip, ib, augment ? draw(cfg_, rng_) : Augment{}, &b.xb[k * fw]);
      const double dp = std::abs(pa - pb), circ = std::min(dp, 1.0 - dp);
      b.same[k] = same_gesture ? 1.f : 0.f;
      b.target[k] = static_cast<float>(2.0 * std::sin(kPi * circ));
    }
  }

 private:
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  // Uniform, or with a focus: the focus with probability focus_share_, else one of the others.
  std::size_t anchor_sequence() {
    const std::size_t n = set_.seqs.size();
    if (focus_ >= n || n < 2) return pick(n);
    if (u01_(rng_) < focus_share_) return focus_;
    const std::size_t i = pick(n - 1);
    return i >= focus_ ? i + 1 : i;
  }
  // A frame of sequence l at phase ph of a random cycle (ph in [0, 1)), with the phase it really has.
  std::pair<std::size_t, double> at_phase(const Labelled& l, double ph) {
    const auto& ap = l.seq->action_points;
    const std::size_t j = l.intervals[pick(l.intervals.size())];
    const double len = ap[j + 1] - ap[j];
    const std::size_t i = l.seq->clip->index_at(ap[j] + ph * len);
    return {i, std::clamp((l.seq->clip->frames[i].t - ap[j]) / len, 0.0, 0.999999)};
  }

  const LabelledSet& set_;
  const EmbeddingConfig& cfg_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
  std::size_t focus_{static_cast<std::size_t>(-1)};
  double focus_share_{0.0};
};

/// Contrastive loss of a batch: same gesture (d - chord)^2, other gestures relu(margin - d)^2.
torch::Tensor batch_loss(nn::Sequential& net, Batch& b, const EmbeddingConfig& cfg) {
  const auto n = static_cast<std::int64_t>(b.same.size());
  const auto in = static_cast<std::int64_t>(cfg.window * kChannels);
  auto ta = torch::from_blob(b.xa.data(), {n, in});
  auto tb = torch::from_blob(b.xb.data(), {n, in});
  auto ts = torch::from_blob(b.same.data(), {n});
  auto tt = torch::from_blob(b.target.data(), {n});
  auto d = torch::sqrt((net->forward(ta) - net->forward(tb)).pow(2).sum(1) + 1e-9);
  auto ls = (ts * (d - tt).pow(2)).sum() / torch::clamp_min(ts.sum(), 1.0);
  auto ld = ((1 - ts) * torch::relu(cfg.margin - d).pow(2)).sum() / torch::clamp_min((1 - ts).sum(), 1.0);
  return ls + ld;
}

}  // namespace

Result<std::shared_ptr<MotionEmbedding>> MotionEmbedding::train(const std::vector<EmbeddingSequence>& data,
                                                                const EmbeddingConfig& cfg,
                                                                const std::function<void(int, int, double)>& progress) {
  if (auto st = validate(cfg); !st) return st.error();
  auto set = label_all(data, cfg.max_interval_s);
  if (!set) return set.error();
  auto impl = std::make_unique<Impl>();
  impl->cfg = cfg;
  impl->log.labelled_frames = set->frames;
  impl->log.sequences = set->seqs.size();
  impl->log.gestures = set->by_gesture.size();
  // Per-channel normalisation over the labelled frames.
  std::vector<double> sum(kChannels, 0.0), sq(kChannels, 0.0);
  for (const auto& l : set->seqs)
    for (const auto& [i, ph] : l.frames)
      for (int c = 0; c < kChannels; ++c) {
        const double v = l.seq->clip->frames[i].v[c];
        sum[c] += v;
        sq[c] += v * v;
      }
  impl->mean.resize(kChannels);
  impl->sd.resize(kChannels);
  const auto nf = static_cast<double>(set->frames);
  for (int c = 0; c < kChannels; ++c) {
    const double m = sum[c] / nf;
    impl->mean[c] = static_cast<float>(m);
    impl->sd[c] = static_cast<float>(std::sqrt(std::max(1e-8, sq[c] / nf - m * m)));
  }
  torch::set_num_threads(cfg.threads);
  torch::manual_seed(cfg.seed);
  const auto in = static_cast<std::int64_t>(cfg.window * kChannels);
  const auto h = static_cast<std::int64_t>(cfg.hidden);
  impl->net = nn::Sequential(nn::Linear(in, h), nn::ReLU(), nn::Linear(h, h), nn::ReLU(), nn::Linear(h, kChannels));
  torch::optim::Adam opt(impl->net->parameters(), torch::optim::AdamOptions(cfg.lr));
  PairSampler sampler(*set, cfg, cfg.seed);
  const Impl& im = *impl;
  const auto fill = [&im](const MotionClip& c, std::size_t i, const Augment& a, float* dst) { im.fill(c, i, a, dst); };
  Batch batch;
  impl->net->train();
  for (int epoch = 1; epoch <= cfg.epochs; ++epoch) {
    double total = 0.0;
    for (int it = 0; it < cfg.batches; ++it) {
      sampler.sample(fill, true, batch);
      auto loss = batch_loss(impl->net, batch, cfg);
      opt.zero_grad();
      loss.backward();
      opt.step();
      total += loss.item<double>();
    }
    impl->log.epoch_loss.push_back(total / cfg.batches);
    if (progress) progress(epoch, cfg.epochs, impl->log.epoch_loss.back());
  }
  impl->net->eval();
  torch::set_num_threads(1);  // apply() is called per clip from a single-threaded evaluation: small matrices
  return std::shared_ptr<MotionEmbedding>(new MotionEmbedding(std::move(impl)));
}

Status validate(const EmbeddingAdaptConfig& c) {
  auto bad = [](const std::string& f, const std::string& range) {
    return make_error(ErrorCode::InvalidArgument, "embedding adaptation: " + f + " must be in " + range);
  };
  if (c.batches < 1 || c.batches > 100000) return bad("batches", "[1, 100000]");
  if (!(c.lr > 0.0 && c.lr <= 1.0)) return bad("lr", "(0, 1]");
  if (!(c.user_share >= 0.0 && c.user_share <= 1.0)) return bad("user_share", "[0, 1]");
  return {};
}

Result<std::shared_ptr<MotionEmbedding>> MotionEmbedding::adapted(const EmbeddingSequence& user,
                                                                  const std::vector<EmbeddingSequence>& replay,
                                                                  const EmbeddingAdaptConfig& acfg) const {
  if (auto st = validate(acfg); !st) return st.error();
  if (!user.clip) return make_error(ErrorCode::InvalidArgument, "embedding adaptation: the user's sequence has no clip");
  const auto own = label(user, impl_->cfg.max_interval_s);
  if (own.frames.empty())
    return make_error(ErrorCode::InvalidArgument, "embedding adaptation: the user's sequence has no two action points at most " +
                                                      std::to_string(impl_->cfg.max_interval_s) + " s apart");
  auto set = label_all(replay, impl_->cfg.max_interval_s);
  if (!set) return set.error();
  const std::size_t u = set->seqs.size();
  set->by_gesture[user.gesture].push_back(u);
  set->frames += own.frames.size();
  set->seqs.push_back(own);
  auto impl = std::make_unique<Impl>();
  impl->cfg = impl_->cfg;
  impl->log = impl_->log;
  impl->mean = impl_->mean;
  impl->sd = impl_->sd;
  impl->net = nn::Sequential(std::dynamic_pointer_cast<nn::SequentialImpl>(impl_->net->clone()));
  torch::set_num_threads(impl->cfg.threads);
  torch::optim::Adam opt(impl->net->parameters(), torch::optim::AdamOptions(acfg.lr));
  PairSampler sampler(*set, impl->cfg, acfg.seed);
  sampler.focus(u, acfg.user_share);
  const Impl& im = *impl;
  const auto fill = [&im](const MotionClip& c, std::size_t i, const Augment& a, float* dst) { im.fill(c, i, a, dst); };
  Batch batch;
  impl->net->train();
  double total = 0.0;
  for (int it = 0; it < acfg.batches; ++it) {
    sampler.sample(fill, true, batch);
    auto loss = batch_loss(impl->net, batch, impl->cfg);
    opt.zero_grad();
    loss.backward();
    opt.step();
    total += loss.item<double>();
  }
  impl->log.epoch_loss.push_back(total / acfg.batches);  // the adaptation's mean loss, as a last epoch
  impl->net->eval();
  torch::set_num_threads(1);
  return std::shared_ptr<MotionEmbedding>(new MotionEmbedding(std::move(impl)));
}

Result<double> MotionEmbedding::loss(const std::vector<EmbeddingSequence>& data, int batches, std::uint64_t seed) const {
  if (batches < 1) return make_error(ErrorCode::InvalidArgument, "embedding: batches must be >= 1");
  auto set = label_all(data, impl_->cfg.max_interval_s);
  if (!set) return set.error();
  torch::NoGradGuard no_grad;
  PairSampler sampler(*set, impl_->cfg, seed);
  const Impl& im = *impl_;
  const auto fill = [&im](const MotionClip& c, std::size_t i, const Augment& a, float* dst) { im.fill(c, i, a, dst); };
  Batch batch;
  double total = 0.0;
  for (int it = 0; it < batches; ++it) {
    sampler.sample(fill, false, batch);
    total += batch_loss(impl_->net, batch, impl_->cfg).item<double>();
  }
  return total / batches;
}

MotionClip MotionEmbedding::apply(const MotionClip& clip) const {
  MotionClip out = clip;
  if (clip.empty()) return out;
  const auto fw = static_cast<std::size_t>(impl_->cfg.window * kChannels);
  std::vector<float> x(clip.size() * fw);
  for (std::size_t i = 0; i < clip.size(); ++i) impl_->fill(clip, i, Augment{}, &x[i * fw]);
  torch::NoGradGuard no_grad;
  const auto n = static_cast<std::int64_t>(clip.size());
  auto y = impl_->net->forward(torch::from_blob(x.data(), {n, static_cast<std::int64_t>(fw)})).contiguous();
  auto acc = y.accessor<float, 2>();
  for (std::size_t i = 0; i < clip.size(); ++i)
    for (int c = 0; c < kChannels; ++c) out.frames[i].v[c] = acc[static_cast<std::int64_t>(i)][c];
  return out;
}

}  // namespace hrc::collaboration
