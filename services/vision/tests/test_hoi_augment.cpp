// Training-time augmentation and derived input features (hand_augment.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hand_augment.hpp"
#include "hand_frame.hpp"

namespace hv = hrc::vision;

namespace {

hv::HandLandmarks random_hand(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.2f, 0.8f);
  hv::HandLandmarks h{};
  for (auto& p : h) p = {u(rng), u(rng), u(rng) - 0.5f};
  return h;
}

double dist(const hv::HandLandmarks& h, std::size_t i, std::size_t j) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (h[i][k] - h[j][k]) * (h[i][k] - h[j][k]);
  return std::sqrt(s);
}

std::array<double, 3> mean(const hv::HandLandmarks& h) {
  std::array<double, 3> m{};
  for (const auto& p : h)
    for (int k = 0; k < 3; ++k) m[k] += p[k] / 21.0;
  return m;
}

}  // namespace

TEST(HandAugment, RotateHandHandComputed) {
  hv::HandLandmarks h{};
  for (auto& p : h) p = {0.f, 0.f, 0.f};
  h[0] = {1.f, 0.f, 0.f};  // centroid (1/21, 0, 0)
  const auto r = hv::rotate_hand(h, 0, 0, 2, 90);  // +90 deg about z (axis normalised)
  const double c = 1.0 / 21.0;
  EXPECT_NEAR(r[0][0], c, 1e-6);
  EXPECT_NEAR(r[0][1], 1.0 - c, 1e-6);
  EXPECT_NEAR(r[1][0], c, 1e-6);
  EXPECT_NEAR(r[1][1], -c, 1e-6);
  EXPECT_NEAR(r[1][2], 0.0, 1e-6);
}

TEST(HandAugment, RandomRotationKeepsPairwiseDistancesAndCentroid) {
  const auto h = random_hand(7);
  hv::HandAugment a;
  a.rotate = 90;
  std::mt19937_64 rng(3);
  for (int t = 0; t < 5; ++t) {
    const auto r = hv::augment_hand(h, a, rng);
    double moved = 0;
    for (std::size_t i = 0; i < 21; ++i) {
      for (int k = 0; k < 3; ++k) moved += std::abs(r[i][k] - h[i][k]);
      for (std::size_t j = i + 1; j < 21; ++j) EXPECT_NEAR(dist(r, i, j), dist(h, i, j), 1e-5);
    }
    EXPECT_GT(moved, 1e-3);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean(r)[k], mean(h)[k], 1e-5);
    // the palm frame of a rigidly moved hand is unchanged
    const auto p = hv::palm_frame(h), q = hv::palm_frame(r);
    for (std::size_t i = 0; i < 21; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[i][k], q[i][k], 1e-4);
  }
}

TEST(HandAugment, DepthScaleChangesOnlyZAboutItsMean) {
  const auto h = random_hand(11);
  hv::HandAugment a;
  a.depth = 0.5;
  std::mt19937_64 rng(5);
  const auto r = hv::augment_hand(h, a, rng);
  const double mz = mean(h)[2];
  const double k = (r[3][2] - mz) / (h[3][2] - mz);
  EXPECT_GE(k, 0.5);
  EXPECT_LE(k, 1.5);
  EXPECT_GT(std::abs(k - 1.0), 1e-6);
  for (std::size_t i = 0; i < 21; ++i) {
    EXPECT_FLOAT_EQ(r[i][0], h[i][0]);
    EXPECT_FLOAT_EQ(r[i][1], h[i][1]);
    EXPECT_NEAR(r[i][2] - mz, k * (h[i][2] - mz), 1e-5);
  }
}

TEST(HandAugment, FingerScaleKeepsTheWristAndBoneDirections) {
  const auto h = random_hand(13);
  hv::HandAugment a;
  a.finger = 0.2;
  std::mt19937_64 rng(9);
  const auto r = hv::augment_hand(h, a, rng);
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(r[0][k], h[0][k]);
  for (std::size_t base : {1u, 5u, 9u, 13u, 17u}) {
    std::size_t prev = 0;
    const double k0 = dist(r, base, 0) / dist(h, base, 0);  // the finger's factor
    EXPECT_GE(k0, 0.8 - 1e-6);
    EXPECT_LE(k0, 1.2 + 1e-6);
    for (std::size_t i = base; i < base + 4; ++i) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r[i][c] - r[prev][c], k0 * (h[i][c] - h[prev][c]), 1e-5);
      prev = i;
    }
  }
}

TEST(HandAugment, ScaleAndNoise) {
  const auto h = random_hand(17);
  std::mt19937_64 rng(1);
  EXPECT_EQ(hv::augment_hand(h, {}, rng), h);  // everything off: unchanged
  hv::HandAugment a;
  a.scale = 0.3;
  const auto r = hv::augment_hand(h, a, rng);
  const double k = dist(r, 0, 1) / dist(h, 0, 1);
  EXPECT_GE(k, 0.7);
  EXPECT_LE(k, 1.3);
  for (std::size_t i = 0; i < 21; ++i)
    for (std::size_t j = i + 1; j < 21; ++j) EXPECT_NEAR(dist(r, i, j), k * dist(h, i, j), 1e-5);
  hv::HandAugment n;
  n.noise = 0.01;
  double sq = 0;
  for (int t = 0; t < 50; ++t) {
    const auto q = hv::augment_hand(h, n, rng);
    for (std::size_t i = 0; i < 21; ++i)
      for (int c = 0; c < 3; ++c) sq += (q[i][c] - h[i][c]) * (q[i][c] - h[i][c]);
  }
  EXPECT_NEAR(std::sqrt(sq / (50 * 63)), 0.01, 0.001);
}

TEST(HandFeatures, NamesAndShapes) {
  EXPECT_TRUE(hv::known_features("xyz"));
  EXPECT_TRUE(hv::known_features("xyz+dist"));
  EXPECT_TRUE(hv::known_features("xyz+angles"));
  EXPECT_TRUE(hv::known_features("xyz+dist+angles"));
  EXPECT_FALSE(hv::known_features("dist"));
  EXPECT_FALSE(hv::known_features("xyz+dist+dist"));
  EXPECT_FALSE(hv::known_features("xyz+foo"));
  EXPECT_EQ(hv::extra_feature_count("xyz"), 0u);
  EXPECT_EQ(hv::extra_feature_count("xyz+dist"), 210u);
  EXPECT_EQ(hv::extra_feature_count("xyz+angles"), 19u);
  EXPECT_EQ(hv::extra_feature_count("xyz+dist+angles"), 229u);
  const auto h = random_hand(3);
  EXPECT_TRUE(hv::extra_features(h, "xyz").empty());
  EXPECT_EQ(hv::extra_features(h, "xyz+dist").size(), 210u);
  EXPECT_EQ(hv::extra_features(h, "xyz+dist+angles").size(), 229u);
}

TEST(HandFeatures, HandComputedDistancesAndAngles) {
  // wrist at 0; index MCP (5) at (1,1,0), pinky MCP (17) at (-1,1,0): palm length 1.
  // Every finger straight along +y from its base: base bone from the wrist is not along y,
  // the next bones are, so the first cosine is (base direction . y) and the other two are 1.
  hv::HandLandmarks h{};
  const float bx[5] = {2.f, 1.f, 0.f, -0.5f, -1.f};
  const std::size_t base[5] = {1, 5, 9, 13, 17};
  for (std::size_t f = 0; f < 5; ++f)
    for (std::size_t j = 0; j < 4; ++j) h[base[f] + j] = {bx[f], 1.f + float(j), 0.f};
  h[8] = {1.f, 3.f, 1.f};  // index tip bent: bone 7 -> 8 = (0, 0, 1), 90 deg to 6 -> 7
  const auto d = hv::extra_features(h, "xyz+dist");
  EXPECT_NEAR(d[0], std::sqrt(5.0), 1e-5);           // |p0 - p1| / 1
  EXPECT_NEAR(d[3], std::sqrt(20.0), 1e-5);          // pair (0, 4): p4 = (2, 4, 0)
  EXPECT_NEAR(d[20 + 19 + 18 + 17 + 3], std::sqrt(3.0), 1e-5);  // pair (4, 8): row 4 starts at 74
  const auto a = hv::extra_features(h, "xyz+angles");
  ASSERT_EQ(a.size(), 19u);
  EXPECT_NEAR(a[0], 1.0 / std::sqrt(5.0), 1e-5);     // thumb: (2,1,0)/sqrt5 . (0,1,0)
  EXPECT_NEAR(a[1], 1.0, 1e-6);
  EXPECT_NEAR(a[3], 1.0 / std::sqrt(2.0), 1e-5);     // index: (1,1,0)/sqrt2 . (0,1,0)
  EXPECT_NEAR(a[5], 0.0, 1e-6);                      // index 6->7 (0,1,0) vs 7->8 (0,0,1)
  EXPECT_NEAR(a[6], 1.0, 1e-6);                      // middle finger: straight from the wrist
  EXPECT_NEAR(a[15], 1.0, 1e-6);                     // neighbouring base bones parallel
}

TEST(HandFeatures, DistancesAreRotationAndScaleInvariant) {
  const auto h = random_hand(21);
  auto r = hv::rotate_hand(h, 0.3, -1.0, 0.5, 70);
  for (auto& p : r)
    for (auto& v : p) v = 0.4f * v + 0.1f;
  const auto a = hv::extra_features(h, "xyz+dist+angles"), b = hv::extra_features(r, "xyz+dist+angles");
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-4) << i;
}

TEST(HandAugment, JointBendKeepsBoneLengthsAndThePalm) {
  const auto h = random_hand(23);
  hv::HandAugment a;
  a.bend = 30;
  std::mt19937_64 rng(2);
  const auto r = hv::augment_hand(h, a, rng);
  for (std::size_t base : {1u, 5u, 9u, 13u, 17u}) {
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(r[base][k], h[base][k]);  // joints at the base do not move
    EXPECT_NEAR(dist(r, 0, base), dist(h, 0, base), 1e-6);
    for (std::size_t i = base + 1; i < base + 4; ++i) EXPECT_NEAR(dist(r, i - 1, i), dist(h, i - 1, i), 1e-5);
  }
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(r[0][k], h[0][k]);
  double moved = 0;
  for (int k = 0; k < 3; ++k) moved += std::abs(r[8][k] - h[8][k]);
  EXPECT_GT(moved, 1e-4);
}
