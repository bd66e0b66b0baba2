// Ensembles of landmark networks and extra input features: averaging, storage, load errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "hoi/grasp_classifier.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;

namespace {

struct EnsembleTest : testing::Test {
  fs::path dir = fs::temp_directory_path() / ("test_hoi_ensemble_" + std::to_string(::getpid()));
  hv::LandmarkNetSpec spec = [] {
    hv::LandmarkNetSpec s;
    s.format = hv::kGraspModelFormat;
    s.classes = {"bottle", "cube", "plier"};
    s.transform = "palm";
    return s;
  }();
  void SetUp() override { hv::set_torch_threads(1); }
  void TearDown() override { fs::remove_all(dir); }
  static std::vector<hv::HandLandmarks> hands() {
    std::vector<hv::HandLandmarks> v;
    for (int n = 0; n < 3; ++n) {
      hv::HandLandmarks h{};
      for (std::size_t i = 0; i < 21; ++i)
        h[i] = {0.03f * float(i) + 0.01f * float(n), 0.5f + 0.02f * float(i % 4), 0.1f * float((i + n) % 3)};
      v.push_back(h);
    }
    return v;
  }
  nlohmann::json meta(const fs::path& d) const {
    std::ifstream in(d / "meta.json");
    return nlohmann::json::parse(in);
  }
};

}  // namespace

TEST(EnsembleLogits, HandComputed) {
  // softmax(0, ln 3) = (1/4, 3/4), softmax(0, 0) = (1/2, 1/2): mean (3/8, 5/8)
  const auto l = hv::ensemble_logits({{0.f, std::log(3.f)}, {0.f, 0.f}});
  ASSERT_EQ(l.size(), 2u);
  EXPECT_NEAR(l[0], std::log(0.375), 1e-6);
  EXPECT_NEAR(l[1], std::log(0.625), 1e-6);
  const auto p = hv::softmax(l);
  EXPECT_NEAR(p[0], 0.375, 1e-6);
  // one member: the log of its softmax (same arg-max, same probabilities)
  const auto one = hv::ensemble_logits({{1.f, 2.f, 4.f}});
  const auto q = hv::softmax({1.f, 2.f, 4.f});
  for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(one[c], std::log(q[c]), 1e-6);
  EXPECT_THROW((void)hv::ensemble_logits({{0.f, 1.f}, {0.f}}), hv::ModelError);
}

TEST_F(EnsembleTest, CombinedModelAveragesItsMembersAndRoundTrips) {
  std::vector<hv::LandmarkNet> parts;
  for (std::uint64_t s = 1; s <= 3; ++s) parts.push_back(hv::LandmarkNet::create(spec, s));
  const auto x = hands();
  std::vector<std::vector<std::vector<float>>> member_logits;
  for (const auto& p : parts) member_logits.push_back(p.logits(x));
  auto ens = hv::LandmarkNet::combine(std::move(parts));
  EXPECT_EQ(ens.members(), 3u);
  ens.spec().thresholds = {-0.5f, -0.6f, -0.7f};
  const auto l = ens.logits(x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto expect = hv::ensemble_logits({member_logits[0][i], member_logits[1][i], member_logits[2][i]});
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(l[i][c], expect[c], 1e-5);
  }
  ens.save(dir);
  for (const char* f : {"member_0.pt", "member_1.pt", "member_2.pt", "meta.json"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "weights.pt"));
  const auto j = meta(dir);
  EXPECT_EQ(j["version"], 2);
  EXPECT_EQ(j["members"].size(), 3u);
  const auto clf = hv::GraspClassifier::load(dir);
  EXPECT_EQ(clf.net().members(), 3u);
  EXPECT_EQ(clf.net().spec().thresholds, ens.spec().thresholds);
  const auto l2 = clf.net().logits(x);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(l2[i][c], l[i][c]);
}

TEST_F(EnsembleTest, MissingMemberFileIsNamed) {
  std::vector<hv::LandmarkNet> parts;
  parts.push_back(hv::LandmarkNet::create(spec, 1));
  parts.push_back(hv::LandmarkNet::create(spec, 2));
  hv::LandmarkNet::combine(std::move(parts)).save(dir);
  fs::remove(dir / "member_1.pt");
  try {
    (void)hv::GraspClassifier::load(dir);
    FAIL();
  } catch (const hv::ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find((dir / "member_1.pt").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  }
  // a bad members field
  auto j = meta(dir);
  j["members"] = nlohmann::json::array();
  std::ofstream(dir / "meta.json") << j.dump();
  try {
    (void)hv::GraspClassifier::load(dir);
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("'members'"), std::string::npos) << e.what();
  }
}

TEST_F(EnsembleTest, CombineRejectsDifferentSpecs) {
  auto other = spec;
  other.classes = {"bottle", "cube", "ball"};
  std::vector<hv::LandmarkNet> parts;
  parts.push_back(hv::LandmarkNet::create(spec));
  parts.push_back(hv::LandmarkNet::create(other));
  try {
    (void)hv::LandmarkNet::combine(std::move(parts));
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("classes"), std::string::npos) << e.what();
  }
  auto g = spec;
  g.format = "hrc-gesture-model";
  std::vector<hv::LandmarkNet> p2;
  p2.push_back(hv::LandmarkNet::create(spec));
  p2.push_back(hv::LandmarkNet::create(g));
  EXPECT_THROW((void)hv::LandmarkNet::combine(std::move(p2)), hv::ModelError);
}

TEST_F(EnsembleTest, MembersWithDifferentPipelinesRoundTrip) {
  // cnn/palm/xyz + mlp/none/xyz+dist + cnn/palm2d/xyz+angles: each member sees its own input
  std::vector<hv::LandmarkNetSpec> specs(3, spec);
  specs[1].arch = "mlp";
  specs[1].transform = "none";
  specs[1].features = "xyz+dist";
  specs[2].transform = "palm2d";
  specs[2].features = "xyz+angles";
  std::vector<hv::LandmarkNet> parts;
  std::vector<std::vector<std::vector<float>>> single;
  const auto x = hands();
  for (std::size_t i = 0; i < 3; ++i) {
    parts.push_back(hv::LandmarkNet::create(specs[i], 10 + i));
    single.push_back(parts.back().logits(x));
  }
  const auto ens = hv::LandmarkNet::combine(std::move(parts));
  EXPECT_EQ(ens.member_pipeline(0), "cnn/palm/xyz");
  EXPECT_EQ(ens.member_pipeline(1), "mlp/none/xyz+dist");
  EXPECT_EQ(ens.member_pipeline(2), "cnn/palm2d/xyz+angles");
  ens.save(dir);
  const auto j = meta(dir);
  EXPECT_EQ(j["members"][1]["file"], "member_1.pt");
  EXPECT_EQ(j["members"][1]["transform"], "none");
  EXPECT_EQ(j["members"][2]["features"], "xyz+angles");
  const auto back = hv::GraspClassifier::load(dir);
  EXPECT_EQ(back.net().member_pipeline(1), "mlp/none/xyz+dist");
  const auto l = back.net().logits(x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto want = hv::ensemble_logits({single[0][i], single[1][i], single[2][i]});
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(l[i][c], want[c], 1e-5);
  }
  // a member entry with an unknown transform is named
  auto bad = j;
  bad["members"][2]["transform"] = "spin";
  std::ofstream(dir / "meta.json") << bad.dump();
  try {
    (void)hv::GraspClassifier::load(dir);
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("members[2].transform"), std::string::npos) << e.what();
  }
}

TEST_F(EnsembleTest, SingleXyzModelKeepsTheVersion1Layout) {
  hv::LandmarkNet::create(spec).save(dir);
  EXPECT_TRUE(fs::exists(dir / "weights.pt"));
  const auto j = meta(dir);
  EXPECT_EQ(j["version"], 1);
  EXPECT_FALSE(j.contains("members"));
  // a meta.json of an older build (no input.features) still loads as "xyz"
  auto old = j;
  old["input"].erase("features");
  std::ofstream(dir / "meta.json") << old.dump();
  EXPECT_EQ(hv::GraspClassifier::load(dir).net().spec().features, "xyz");
}

TEST_F(EnsembleTest, ExtraFeaturesShapesRoundTripAndErrors) {
  for (const char* arch : {"cnn", "mlp"}) {
    for (const char* feat : {"xyz+dist", "xyz+angles", "xyz+dist+angles"}) {
      auto s = spec;
      s.arch = arch;
      s.features = feat;
      const auto net = hv::LandmarkNet::create(s, 4);
      EXPECT_EQ(net.output_shape(2), (std::vector<std::int64_t>{2, 3})) << arch << ' ' << feat;
      const auto d = dir / (std::string(arch) + feat);
      net.save(d);
      EXPECT_EQ(meta(d)["version"], 2);
      const auto back = hv::GraspClassifier::load(d);
      EXPECT_EQ(back.net().spec().features, feat);
      const auto a = net.logits(hands()), b = back.net().logits(hands());
      for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(a[i][c], b[i][c]);
    }
  }
  // weights of an xyz model under a meta.json that says xyz+dist: a clear error naming the file
  auto s = spec;
  s.features = "xyz+dist";
  hv::LandmarkNet::create(s).save(dir / "dist");
  hv::LandmarkNet::create(spec).save(dir / "plain");
  fs::copy_file(dir / "plain" / "weights.pt", dir / "dist" / "weights.pt", fs::copy_options::overwrite_existing);
  try {
    (void)hv::GraspClassifier::load(dir / "dist");
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "dist" / "weights.pt").string()), std::string::npos) << e.what();
  }
  auto j = meta(dir / "dist");
  j["input"]["features"] = "xyz+curvature";
  std::ofstream(dir / "dist" / "meta.json") << j.dump();
  try {
    (void)hv::GraspClassifier::load(dir / "dist");
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("input.features"), std::string::npos) << e.what();
  }
}

TEST_F(EnsembleTest, TrainingAnEnsembleGivesKMembers) {
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  for (int r = 0; r < 8; ++r)
    for (std::size_t i = 0; i < 3; ++i) { x.push_back(hands()[i]); y.push_back(i); }
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = 2;
  cfg.threads = 1;
  cfg.ensemble = 2;
  cfg.depth = 0.2;
  cfg.finger = 0.1;
  cfg.label_smoothing = 0.1;
  auto s = spec;
  s.features = "xyz+dist";
  const auto net = hv::LandmarkNet::train(s, x, y, cfg);
  EXPECT_EQ(net.members(), 2u);
  const auto l = net.logits(hands());
  for (const auto& row : l) {
    double p = 0;
    for (float v : row) p += std::exp(v);
    EXPECT_NEAR(p, 1.0, 1e-5);  // log of a mean of probabilities
  }
}

TEST_F(EnsembleTest, InfiniteThresholdsSurviveSaveAndLoad) {
  auto s = spec;
  s.thresholds = {-std::numeric_limits<float>::infinity(), 1.f, std::numeric_limits<float>::infinity()};
  hv::LandmarkNet::create(s).save(dir);
  const auto back = hv::GraspClassifier::load(dir);
  EXPECT_EQ(back.net().spec().thresholds[0], std::numeric_limits<float>::lowest());
  EXPECT_EQ(back.net().spec().thresholds[2], std::numeric_limits<float>::max());
  EXPECT_EQ(back.decide({5.f, 0.f, 0.f}).name, "bottle");  // -inf: every arg-max accepted
  EXPECT_EQ(back.decide({0.f, 0.f, 5.f}).name, "none");
}
