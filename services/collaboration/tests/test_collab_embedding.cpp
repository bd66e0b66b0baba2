// The learned trigger representation (src/learned/motion_embedding.hpp) on synthetic gestures
// whose phase is known exactly: two persons train it, a third (smaller, slower, turned) tests it.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "learned/motion_embedding.hpp"
#include "tools/memo_feature_map.hpp"

namespace hc = hrc::collaboration;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate = 30.0;

struct Person {
  double amplitude, period, turn_rad;
  bool mirrored{false};  ///< the person's own style: left and right swapped (the other hand performs)
};

/// Body-centred clip of `reps` repetitions: gesture 1 circles the right hand in the frontal (x-y)
/// plane, gesture 2 the left hand in the sagittal (y-z) plane; an action point at every cycle start
/// (phase 0). Small tracking noise.
hc::MotionClip gesture_clip(int gesture, const Person& p, int reps, std::vector<double>& aps, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.004);
  hc::MotionClip c;
  c.rate_hz = kRate;
  const int n = static_cast<int>(std::round(reps * p.period * kRate));
  for (int i = 0; i < n; ++i) {
    const double t = i / kRate, ph = 2.0 * kPi * t / p.period;
    hc::Vec9 v = hc::Vec9::Zero();
    v.segment<3>(3) = Eigen::Vector3d(-0.2, -0.4, 0.1);  // left hand, idle
    v.segment<3>(6) = Eigen::Vector3d(0.2, -0.4, 0.1);   // right hand, idle
    const double r = 0.2 * p.amplitude;
    if (gesture == 1) v.segment<3>(6) = Eigen::Vector3d(0.3 + r * std::cos(ph), -0.1 + r * std::sin(ph), 0.2);
    else v.segment<3>(3) = Eigen::Vector3d(-0.3, -0.1 + r * std::sin(ph), 0.2 + r * std::cos(ph));
    if (p.mirrored) {
      const Eigen::Vector3d lh = v.segment<3>(3), rh = v.segment<3>(6);
      v.segment<3>(3) = Eigen::Vector3d(-rh[0], rh[1], rh[2]);
      v.segment<3>(6) = Eigen::Vector3d(-lh[0], lh[1], lh[2]);
    }
    for (int k = 1; k < 3; ++k) {  // the person turned about the vertical (y)
      const Eigen::Vector3d x = v.segment<3>(3 * k);
      v.segment<3>(3 * k) = Eigen::Vector3d(std::cos(p.turn_rad) * x[0] + std::sin(p.turn_rad) * x[2], x[1],
                                            -std::sin(p.turn_rad) * x[0] + std::cos(p.turn_rad) * x[2]);
    }
    for (int k = 0; k < 9; ++k) v[k] += noise(rng);
    c.frames.push_back({t, v});
  }
  aps.clear();
  for (int j = 0; j <= reps; ++j) aps.push_back(j * p.period);
  return c;
}

hc::EmbeddingConfig small_config() {
  hc::EmbeddingConfig cfg;
  cfg.window = 8;
  cfg.hidden = 32;
  cfg.epochs = 12;
  cfg.batches = 40;
  cfg.batch = 64;
  cfg.threads = 1;
  cfg.seed = 7;
  return cfg;
}

/// Two training persons, 8 repetitions of each gesture.
struct TrainingSet {
  std::vector<hc::MotionClip> clips;
  std::vector<std::vector<double>> aps;
  std::vector<hc::EmbeddingSequence> data;
  TrainingSet() {
    const std::vector<Person> train{{1.0, 1.2, 0.0}, {1.2, 1.6, 0.1}};
    clips.reserve(4);
    aps.reserve(4);
    for (std::size_t p = 0; p < train.size(); ++p)
      for (int g : {1, 2}) {
        aps.emplace_back();
        clips.push_back(gesture_clip(g, train[p], 8, aps.back(), static_cast<unsigned>(10 * p + g)));
      }
    for (std::size_t i = 0; i < clips.size(); ++i)
      data.push_back({&clips[i], aps[i], i % 2 == 0 ? 1 : 2, i < 2 ? "p1" : "p2"});
  }
  TrainingSet(const TrainingSet&) = delete;  // data points into clips
  TrainingSet& operator=(const TrainingSet&) = delete;
};

}  // namespace

TEST(EmbeddingTest, SamePhaseMapsTogetherForAnUnseenPersonAndGesturesStayApart) {
  const TrainingSet set;
  const auto& data = set.data;
  std::vector<double> losses;
  auto m = hc::MotionEmbedding::train(data, small_config(), [&](int, int, double l) { losses.push_back(l); });
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(losses.size(), 12u);
  EXPECT_LT(losses.back(), 0.5 * losses.front());
  EXPECT_EQ((*m)->log().gestures, 2u);

  const Person unseen{0.9, 1.4, 0.15};
  std::vector<double> ap1, ap2;
  const auto e1 = (*m)->apply(gesture_clip(1, unseen, 6, ap1, 99));
  const auto e2 = (*m)->apply(gesture_clip(2, unseen, 6, ap2, 98));
  ASSERT_EQ(e1.size(), static_cast<std::size_t>(std::round(6 * 1.4 * kRate)));
  const auto at = [&](const hc::MotionClip& e, int rep, double phase) {
    return e.frames[e.index_at((rep + phase) * unseen.period)].v;
  };
  double same = 0, opposite = 0, across = 0;
  int n = 0;
  for (double ph = 0.05; ph < 1.0; ph += 0.1, ++n) {
    same += (at(e1, 2, ph) - at(e1, 4, ph)).norm();          // two repetitions, same phase
    opposite += (at(e1, 2, ph) - at(e1, 2, std::fmod(ph + 0.5, 1.0))).norm();  // half a cycle apart
    across += (at(e1, 3, ph) - at(e2, 3, ph)).norm();        // the other gesture
  }
  same /= n;
  opposite /= n;
  across /= n;
  // The training objective on the unseen person (no augmentation) is well below the first epoch's.
  std::vector<double> ap1b, ap2b;
  const auto u1 = gesture_clip(1, unseen, 6, ap1b, 99), u2 = gesture_clip(2, unseen, 6, ap2b, 98);
  const auto held = (*m)->loss({{&u1, ap1b, 1, "u"}, {&u2, ap2b, 2, "u"}});
  ASSERT_TRUE(held) << held.error().message;
  EXPECT_LT(*held, 0.5 * losses.front()) << *held;
  EXPECT_FALSE((*m)->loss({{&u1, ap1b, 1, "u"}}));  // one gesture: no pairs across gestures
  EXPECT_FALSE((*m)->loss({{&u1, ap1b, 1, "u"}, {&u2, ap2b, 2, "u"}}, 0));
  // Trained towards chord distances: 0 for the same phase, 2 half a cycle apart, >= 2 across.
  EXPECT_LT(same, 0.15 * opposite) << "same " << same << " opposite " << opposite;
  EXPECT_GT(opposite, 1.4);  // measured 0.14 and 1.67; after one epoch 0.34 and 1.25
  EXPECT_GT(across, 2.0);
}

TEST(EmbeddingTest, FeaturesAreCausalAndKeepTheTimestamps) {
  std::vector<hc::MotionClip> clips(2);
  std::vector<std::vector<double>> aps(2);
  clips[0] = gesture_clip(1, {1.0, 1.2, 0.0}, 4, aps[0], 1);
  clips[1] = gesture_clip(2, {1.0, 1.2, 0.0}, 4, aps[1], 2);
  auto cfg = small_config();
  cfg.epochs = 1;
  auto m = hc::MotionEmbedding::train({{&clips[0], aps[0], 1, "p"}, {&clips[1], aps[1], 2, "p"}}, cfg);
  ASSERT_TRUE(m) << m.error().message;
  const auto full = (*m)->apply(clips[0]);
  auto prefix_clip = clips[0];
  prefix_clip.frames.resize(50);
  const auto prefix = (*m)->apply(prefix_clip);
  ASSERT_EQ(full.size(), clips[0].size());
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    EXPECT_EQ(prefix.frames[i].t, clips[0].frames[i].t);
    EXPECT_TRUE(prefix.frames[i].v.isApprox(full.frames[i].v, 1e-6)) << "frame " << i;
  }
  EXPECT_TRUE((*m)->apply(hc::MotionClip{}).empty());
}

TEST(EmbeddingTest, BadConfigurationsAndDataAreRejectedWithTheFieldNamed) {
  auto cfg = small_config();
  cfg.window = 2;
  auto st = hc::validate(cfg);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("window must be in [4, 90]"), std::string::npos) << st.error().message;
  cfg = small_config();
  cfg.same_sequence = 0.8;
  cfg.other_gesture = 0.5;
  st = hc::validate(cfg);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("same_sequence + other_gesture"), std::string::npos);

  std::vector<double> aps;
  const auto one = gesture_clip(1, {1.0, 1.2, 0.0}, 4, aps, 3);
  auto m = hc::MotionEmbedding::train({{&one, aps, 1, "p"}}, small_config());
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, hc::ErrorCode::InvalidArgument);
  EXPECT_NE(m.error().message.find("at least 2 gestures"), std::string::npos) << m.error().message;
  auto none = hc::MotionEmbedding::train({{nullptr, aps, 1, "p"}, {&one, aps, 2, "q"}}, small_config());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no clip"), std::string::npos);
  // Action points further apart than max_interval_s label nothing: a pause, not a cycle.
  auto paused = small_config();
  paused.max_interval_s = 1.0;
  const auto other = gesture_clip(2, {1.0, 1.2, 0.0}, 4, aps, 4);
  auto p = hc::MotionEmbedding::train({{&one, aps, 1, "p"}, {&other, aps, 2, "p"}}, paused);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("found 0"), std::string::npos) << p.error().message;
}

namespace {

/// Mean distance between the same phase of two repetitions and between phases half a cycle apart.
std::pair<double, double> phase_distances(const hc::MotionClip& e, double period, int rep_a, int rep_b) {
  const auto at = [&](int rep, double phase) { return e.frames[e.index_at((rep + phase) * period)].v; };
  double same = 0, opposite = 0;
  int n = 0;
  for (double ph = 0.05; ph < 1.0; ph += 0.1, ++n) {
    same += (at(rep_a, ph) - at(rep_b, ph)).norm();
    opposite += (at(rep_a, ph) - at(rep_a, std::fmod(ph + 0.5, 1.0))).norm();
  }
  return {same / n, opposite / n};
}

}  // namespace

TEST(EmbeddingTest, AdaptationToAUsersAuthoredRepetitionsSeparatesTheirLaterPhases) {
  const TrainingSet set;
  const auto& data = set.data;
  auto cfg = small_config();
  cfg.epochs = 40;  // converged: further training on the replay alone changes little
  auto m = hc::MotionEmbedding::train(data, cfg);
  ASSERT_TRUE(m) << m.error().message;

  // A user with a style no training person has: gesture 1 with the left hand, about where the
  // training persons circle the left hand for gesture 2 (in another plane). The authored part is
  // the first 3 repetitions; 4 and 5 are acted later.
  const Person user{1.0, 1.4, 0.0, true};
  std::vector<double> ap_user, ap_other;
  const auto full = gesture_clip(1, user, 6, ap_user, 51);
  const auto other = gesture_clip(2, {1.0, 1.4, 0.0}, 6, ap_other, 52);  // gesture 2 as trained
  hc::MotionClip authored = full;
  authored.frames.resize(static_cast<std::size_t>(3 * user.period * kRate));
  const std::vector<double> authored_aps(ap_user.begin(), ap_user.begin() + 4);
  const auto before_map = (*m)->apply(full);

  hc::EmbeddingAdaptConfig ac;
  ac.batches = 150;
  ac.lr = 1e-3;
  auto adapted = (*m)->adapted({&authored, authored_aps, 1, "u"}, data, ac);
  ASSERT_TRUE(adapted) << adapted.error().message;
  const auto after_map = (*adapted)->apply(full);
  const auto [same1, opp1] = phase_distances(after_map, user.period, 4, 5);
  // The control: the same further training on a training person's sequence instead of the
  // user's, so it never sees the user's style.
  auto control = (*m)->adapted(data[0], data, ac);
  ASSERT_TRUE(control) << control.error().message;
  // On repetitions it never saw, the copy adapted to the user meets the training objective
  // (pairs within those repetitions and against gesture 2) far better than the base and the
  // control, which map the user's gesture onto gesture 2 (measured: loss 1.14 / 1.07 / 0.28).
  const std::vector<double> later_aps(ap_user.begin() + 3, ap_user.end());
  const std::vector<hc::EmbeddingSequence> later{{&full, later_aps, 1, "u"}, {&other, ap_other, 2, "u"}};
  const auto loss0 = (*m)->loss(later), loss_c = (*control)->loss(later), loss1 = (*adapted)->loss(later);
  ASSERT_TRUE(loss0 && loss_c && loss1);
  EXPECT_LT(*loss1, 0.5 * std::min(*loss0, *loss_c)) << "base " << *loss0 << ", control " << *loss_c << ", adapted " << *loss1;
  const auto across = [&](const hc::MotionEmbedding& e) {  // the user's gesture 1 against gesture 2
    const auto m1 = e.apply(full), m2 = e.apply(other);
    double d = 0;
    for (double ph = 0.05; ph < 1.0; ph += 0.1)
      d += (m1.frames[m1.index_at((4 + ph) * user.period)].v - m2.frames[m2.index_at((4 + ph) * user.period)].v).norm() / 10.0;
    return d;
  };
  const double across0 = across(**m), across_c = across(**control), across1 = across(**adapted);
  EXPECT_GT(across1, 2.0 * std::max(across0, across_c)) << across0 << " / " << across_c << " / " << across1;  // 0.54 / 0.57 / 1.65
  // ... and keeps the user's phases apart: the same phase close, half a cycle apart about 2.
  EXPECT_LT(same1, 0.15 * opp1) << same1 << " / " << opp1;
  EXPECT_GT(opp1, 1.4);
  // The base embedding is a separate model: adapting did not change it.
  const auto again = (*m)->apply(full);
  for (std::size_t i = 0; i < full.size(); i += 17) EXPECT_TRUE(again.frames[i].v.isApprox(before_map.frames[i].v, 1e-6));
  EXPECT_EQ((*adapted)->log().epoch_loss.size(), (*m)->log().epoch_loss.size() + 1);

  // Errors: no labelled cycle (one action point), bad settings, a replay with one gesture.
  auto none = (*m)->adapted({&authored, {0.0}, 1, "u"}, data, ac);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no two action points"), std::string::npos) << none.error().message;
  auto bad = ac;
  bad.user_share = 1.5;
  auto b = (*m)->adapted({&authored, authored_aps, 1, "u"}, data, bad);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("user_share must be in [0, 1]"), std::string::npos) << b.error().message;
  auto one = (*m)->adapted({&authored, authored_aps, 1, "u"}, {data[0]}, ac);
  ASSERT_FALSE(one);
  EXPECT_NE(one.error().message.find("at least 2 gestures"), std::string::npos) << one.error().message;
}

namespace {

/// Counts its calls; maps every coordinate x to 2x.
class CountingMap : public hc::FeatureMap {
 public:
  hc::MotionClip apply(const hc::MotionClip& clip) const override {
    ++calls;
    hc::MotionClip out = clip;
    for (auto& f : out.frames) f.v *= 2.0;
    return out;
  }
  mutable int calls{0};
};

}  // namespace

TEST(MemoFeatureMapTest, MapsEachDistinctClipOnceAndAnswersEqualClipsFromMemory) {
  auto inner = std::make_shared<CountingMap>();
  const hc::cli::MemoFeatureMap memo(inner);
  std::vector<double> aps;
  const auto a = gesture_clip(1, {1.0, 1.2, 0.0}, 2, aps, 1);
  auto b = a;
  b.frames[10].v[4] += 1e-12;  // one value differs: a different clip
  const auto ma = memo.apply(a);
  EXPECT_EQ(inner->calls, 1);
  const auto copy = a;  // an equal clip elsewhere in memory
  const auto ma2 = memo.apply(copy);
  EXPECT_EQ(inner->calls, 1);
  ASSERT_EQ(ma2.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(ma2.frames[i].v, ma.frames[i].v);
  const auto mb = memo.apply(b);
  EXPECT_EQ(inner->calls, 2);
  EXPECT_EQ(mb.frames[10].v[4], 2.0 * b.frames[10].v[4]);
  EXPECT_EQ(memo.size(), 2u);
}
