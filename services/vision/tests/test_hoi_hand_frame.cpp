// Palm-frame input transforms (hand_frame.hpp): hand-computed cases and invariances.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "hand_frame.hpp"
#include "hoi/grasp_classifier.hpp"
#include "hoi/hand_preprocess.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;

namespace {

using M3 = std::array<std::array<double, 3>, 3>;

M3 rotation(double ax, double ay, double az) {  // Rz * Ry * Rx
  const double a = std::cos(ax), b = std::sin(ax), c = std::cos(ay), d = std::sin(ay), e = std::cos(az),
               f = std::sin(az);
  const M3 rx{{{1, 0, 0}, {0, a, -b}, {0, b, a}}}, ry{{{c, 0, d}, {0, 1, 0}, {-d, 0, c}}},
      rz{{{e, -f, 0}, {f, e, 0}, {0, 0, 1}}};
  auto mul = [](const M3& p, const M3& q) {
    M3 r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) r[i][j] += p[i][k] * q[k][j];
    return r;
  };
  return mul(rz, mul(ry, rx));
}

/// R * (h - c) * s + t for every keypoint.
hv::HandLandmarks move(const hv::HandLandmarks& h, const M3& r, double s, std::array<double, 3> t) {
  hv::HandLandmarks out{};
  for (std::size_t i = 0; i < 21; ++i) {
    for (int k = 0; k < 3; ++k) {
      double v = 0;
      for (int m = 0; m < 3; ++m) v += r[k][m] * (h[i][m] - 0.5);
      out[i][k] = static_cast<float>(v * s + t[k]);
    }
  }
  return out;
}

/// A real hand: the first preprocessed plier frame of pedro, session 1.
hv::HandLandmarks real_hand() {
  return hv::load_preprocessed(HRC_SHARED_DATA_DIR "/grasping-patterns/plier_pedro_1.json").front();
}

void expect_near(const hv::HandLandmarks& a, const hv::HandLandmarks& b, float tol) {
  for (std::size_t i = 0; i < 21; ++i)
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(a[i][k], b[i][k], tol) << "point " << i << " coord " << k;
}

}  // namespace

TEST(HandFrame, HandComputedPalmFrame) {
  hv::HandLandmarks h{};
  for (auto& p : h) p = {1, 1, 1};  // wrist (0) at (1, 1, 1)
  h[5] = {1, 3, 2};    // index MCP
  h[17] = {1, 3, 0};   // pinky MCP: mid(5, 17) = (1, 3, 1), palm length 2, e1 = +y
  h[8] = {2, 5, 1};    // a fingertip: d = (1, 4, 0)
  // e1 = (0, 1, 0); e2 = pinky -> index = (0, 0, 1); e3 = e1 x e2 = (1, 0, 0)
  const auto f = hv::palm_frame(h);
  EXPECT_FLOAT_EQ(f[0][0], 0.f);
  EXPECT_FLOAT_EQ(f[5][0], 1.f);    // (0, 2, 1) . e1 / 2
  EXPECT_FLOAT_EQ(f[5][1], 0.5f);   // . e2 / 2
  EXPECT_FLOAT_EQ(f[17][1], -0.5f);
  EXPECT_FLOAT_EQ(f[8][0], 2.f);    // 4 / 2
  EXPECT_FLOAT_EQ(f[8][1], 0.f);
  EXPECT_FLOAT_EQ(f[8][2], 0.5f);   // 1 / 2
  // palm2d: projected wrist -> mid = (0, 2): already +y, length 2
  const auto g = hv::palm_frame_2d(h);
  EXPECT_FLOAT_EQ(g[8][0], 0.5f);
  EXPECT_FLOAT_EQ(g[8][1], 2.f);
  EXPECT_FLOAT_EQ(g[5][2], 0.5f);
}

TEST(HandFrame, PalmFrameIsInvariantToRotationScaleAndTranslation) {
  const auto h = real_hand();
  const auto ref = hv::palm_frame(h);
  for (const auto& angles : std::vector<std::array<double, 3>>{{0.3, -0.7, 1.9}, {2.5, 0.4, -3.0}, {0, 0, 0.8}}) {
    const auto moved = move(h, rotation(angles[0], angles[1], angles[2]), 1.7, {0.2, -0.4, 0.9});
    expect_near(hv::palm_frame(moved), ref, 2e-5f);
    // composed with the upstream preprocessing (centroid, max |coord|, [0, 1]) as in the service
    expect_near(hv::palm_frame(hv::normalise_hand(moved)), ref, 2e-5f);
  }
  // and the rotated hand really differs before the transform
  const auto moved = move(h, rotation(0.3, -0.7, 1.9), 1.0, {0.5, 0.5, 0.5});
  EXPECT_GT(std::abs(moved[8][0] - h[8][0]) + std::abs(moved[8][1] - h[8][1]), 0.05f);
}

TEST(HandFrame, Palm2dIsInvariantToInPlaneRotationOnly) {
  const auto h = real_hand();
  const auto ref = hv::palm_frame_2d(h);
  expect_near(hv::palm_frame_2d(move(h, rotation(0, 0, 2.2), 0.6, {0.1, 0.3, -0.2})), ref, 2e-5f);
  const auto tilted = hv::palm_frame_2d(move(h, rotation(0.8, 0, 0), 1.0, {0.5, 0.5, 0.5}));
  double diff = 0;
  for (std::size_t i = 0; i < 21; ++i) diff += std::abs(tilted[i][1] - ref[i][1]) + std::abs(tilted[i][2] - ref[i][2]);
  EXPECT_GT(diff, 0.1);  // out-of-plane tilt changes the features
}

TEST(HandFrame, MirroredHandNegatesThePalmNormal) {
  const auto h = real_hand();
  const auto a = hv::palm_frame(h);
  const auto b = hv::palm_frame(hv::mirror_x(h));
  for (std::size_t i = 0; i < 21; ++i) {
    EXPECT_NEAR(b[i][0], a[i][0], 1e-5f);
    EXPECT_NEAR(b[i][1], a[i][1], 1e-5f);
    EXPECT_NEAR(b[i][2], -a[i][2], 1e-5f);
  }
}

TEST(HandFrame, DegenerateHandDoesNotProduceNaN) {
  hv::HandLandmarks h{};
  for (auto& p : h) p = {0.5f, 0.5f, 0.f};
  for (const auto& t : {"palm", "palm2d"}) {
    for (const auto& p : hv::transform_hand(h, t))
      for (float v : p) EXPECT_TRUE(std::isfinite(v));
  }
  EXPECT_THROW((void)hv::transform_hand(h, "polar"), hv::ModelError);
}

TEST(HandFrame, ModelAppliesItsTransformAndKeepsItOnLoad) {
  const fs::path dir = fs::temp_directory_path() / ("test_hoi_hand_frame_" + std::to_string(::getpid()));
  hv::set_torch_threads(1);
  hv::LandmarkNetSpec spec;
  spec.format = hv::kGraspModelFormat;
  spec.classes = {"bottle", "cube", "plier", "screwdriver"};
  spec.transform = "palm";
  hv::LandmarkNet::create(spec, 5).save(dir);
  const auto clf = hv::GraspClassifier::load(dir);
  EXPECT_EQ(clf.net().spec().transform, "palm");
  const auto h = real_hand();
  const auto moved = hv::normalise_hand(move(h, rotation(1.1, 0.2, -2.4), 0.8, {0.4, 0.6, 0.1}));
  const auto a = clf.net().logits({h, moved});
  for (std::size_t c = 0; c < 4; ++c) EXPECT_NEAR(a[0][c], a[1][c], 1e-4f);
  // the network without the transform sees different inputs
  spec.transform = "none";
  const auto plain = hv::LandmarkNet::create(spec, 5).logits({h, moved});
  double diff = 0;
  for (std::size_t c = 0; c < 4; ++c) diff += std::abs(plain[0][c] - plain[1][c]);
  EXPECT_GT(diff, 1e-3);
  // an unknown transform in meta.json is reported with its field
  {
    std::ifstream in(dir / "meta.json");
    std::string s((std::istreambuf_iterator<char>(in)), {});
    s.replace(s.find("\"palm\""), 6, "\"polar\"");
    std::ofstream(dir / "meta.json") << s;
  }
  try {
    (void)hv::GraspClassifier::load(dir);
    ADD_FAILURE() << "loaded a model with an unknown transform";
  } catch (const hv::ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("input.transform"), std::string::npos) << msg;
    EXPECT_NE(msg.find("meta.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("polar"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}
