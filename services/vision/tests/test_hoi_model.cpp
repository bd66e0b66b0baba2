#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "calibration.hpp"
#include "hoi/grasp_classifier.hpp"
#include "hoi/grasp_dataset.hpp"
#include "hrc/ml/metrics.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;

namespace {

struct HoiModelTest : testing::Test {
  fs::path dir = fs::temp_directory_path() / ("test_hoi_model_" + std::to_string(::getpid()));
  hv::LandmarkNetSpec spec = [] {
    hv::LandmarkNetSpec s;
    s.format = hv::kGraspModelFormat;
    s.classes = {"bottle", "cube", "plier", "screwdriver"};
    return s;
  }();
  void SetUp() override { hv::set_torch_threads(1); }
  void TearDown() override { fs::remove_all(dir); }
  static hv::HandLandmarks sample() {
    hv::HandLandmarks h{};
    for (std::size_t i = 0; i < 21; ++i) h[i] = {0.03f * float(i), 0.5f, 0.1f * float(i % 3)};
    return h;
  }
};

}  // namespace

TEST_F(HoiModelTest, Shapes) {
  EXPECT_EQ(hv::LandmarkNet::create(spec).output_shape(5), (std::vector<std::int64_t>{5, 4}));
  spec.arch = "mlp";
  EXPECT_EQ(hv::LandmarkNet::create(spec).output_shape(2), (std::vector<std::int64_t>{2, 4}));
}

TEST_F(HoiModelTest, SaveLoadRoundTripKeepsThresholds) {
  spec.thresholds = {1.f, 2.f, 3.f, 4.f};
  const auto net = hv::LandmarkNet::create(spec, 3);
  net.save(dir);
  const auto clf = hv::GraspClassifier::load(dir);
  EXPECT_EQ(clf.net().spec().thresholds, spec.thresholds);
  EXPECT_EQ(clf.net().spec().classes, spec.classes);
  const auto a = net.logits({sample()})[0];
  const auto b = clf.net().logits({sample()})[0];
  for (std::size_t c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(a[c], b[c]);
}

TEST_F(HoiModelTest, ThresholdDecision) {
  spec.thresholds = {1e9f, 1e9f, 1e9f, 1e9f};
  const hv::GraspClassifier clf(hv::LandmarkNet::create(spec));
  const auto r = clf.decide({0.f, 5.f, 1.f, 2.f});
  EXPECT_FALSE(r.object);
  EXPECT_EQ(r.name, "none");
  EXPECT_FLOAT_EQ(r.logit, 5.f);
  spec.thresholds = {0.f, 4.f, 0.f, 0.f};
  const hv::GraspClassifier clf2(hv::LandmarkNet::create(spec));
  EXPECT_EQ(clf2.decide({0.f, 5.f, 1.f, 2.f}).name, "cube");
}

TEST_F(HoiModelTest, LoadErrors) {
  EXPECT_THROW((void)hv::GraspClassifier::load(dir / "missing"), hv::ModelError);
  hv::LandmarkNet::create(spec).save(dir);
  try {
    (void)hv::LandmarkNet::load(dir, "hrc-gesture-model");  // wrong kind of model
    FAIL();
  } catch (const hv::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("'format'"), std::string::npos) << e.what();
  }
  // incompatible: meta says 7 classes, weights have 4
  auto seven = spec;
  seven.classes = {"a", "b", "c", "d", "e", "f", "g"};
  const fs::path other = dir / "seven";
  hv::LandmarkNet::create(seven).save(other);
  fs::copy_file(dir / "weights.pt", other / "weights.pt", fs::copy_options::overwrite_existing);
  try {
    (void)hv::GraspClassifier::load(other);
    FAIL();
  } catch (const hv::ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("expected shape [7"), std::string::npos) << msg;
    EXPECT_NE(msg.find("found [4"), std::string::npos) << msg;
  }
}

TEST_F(HoiModelTest, TinyTrainingOnOneSessionBeatsChanceOnAnother) {
  const auto train = hv::load_grasp_dir(HRC_SHARED_DATA_DIR "/grasping-patterns", spec.classes, {}, {1});
  const auto test = hv::load_grasp_dir(HRC_SHARED_DATA_DIR "/grasping-patterns", spec.classes, {}, {2});
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  for (std::size_t i = 0; i < train.x.size(); i += 3) { x.push_back(train.x[i]); y.push_back(std::size_t(train.label[i])); }
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = 8;
  cfg.threads = 1;
  const auto net = hv::LandmarkNet::train(spec, x, y, cfg);
  hrc::ml::ConfusionMatrix cm(spec.classes);
  const auto logits = net.logits(test.x);
  for (std::size_t i = 0; i < test.x.size(); ++i) cm.add_probs(std::size_t(test.label[i]), hv::softmax(logits[i]));
  EXPECT_GT(cm.report().accuracy, 0.45);  // chance is 0.25
}

TEST(CalibrationTest, HandComputed) {
  // class 0: positives logit 3, 5; a negative (truth -1) assigned to 0 with logit 4.
  const std::vector<std::vector<float>> logits{{3, 0}, {5, 0}, {4, 0}, {0, 2}};
  const auto c = hv::calibrate_thresholds(logits, {0, 0, -1, 1}, 2, 0.5);
  EXPECT_FLOAT_EQ(c[0].threshold, 5.f);   // precision 1.0 at recall 0.5
  EXPECT_DOUBLE_EQ(c[0].precision, 1.0);
  EXPECT_FLOAT_EQ(c[1].threshold, 2.f);
}

TEST(GraspSmootherTest, MeanOfTheLastFramesHandComputed) {
  hv::GraspSmoother s(3);
  EXPECT_EQ(s.push({3.f, 0.f}), (std::vector<float>{3.f, 0.f}));
  EXPECT_EQ(s.push({0.f, 3.f}), (std::vector<float>{1.5f, 1.5f}));
  EXPECT_EQ(s.push({0.f, 6.f}), (std::vector<float>{1.f, 3.f}));
  EXPECT_EQ(s.push({6.f, 0.f}), (std::vector<float>{2.f, 3.f}));  // the first frame has left the window
  s.reset();
  EXPECT_EQ(s.push({1.f, 2.f}), (std::vector<float>{1.f, 2.f}));
  hv::GraspSmoother one(1);
  (void)one.push({9.f, 9.f});
  EXPECT_EQ(one.push({1.f, 2.f}), (std::vector<float>{1.f, 2.f}));
}

TEST(GraspSmootherTest, ExponentialWindowHandComputed) {
  // m_1 = x_1, m_t = m_{t-1} + alpha (x_t - m_{t-1})
  hv::GraspSmoother s(hv::GraspWindow::exponential(0.5));
  EXPECT_EQ(s.push({4.f, 0.f}), (std::vector<float>{4.f, 0.f}));
  EXPECT_EQ(s.push({0.f, 4.f}), (std::vector<float>{2.f, 2.f}));
  EXPECT_EQ(s.push({0.f, 8.f}), (std::vector<float>{1.f, 5.f}));
  s.reset();
  EXPECT_EQ(s.push({1.f, 2.f}), (std::vector<float>{1.f, 2.f}));
  // probs: the running mean of the softmax, then its log: (0.5, 0.5) and (0.75, 0.25) -> (0.625, 0.375)
  hv::GraspSmoother p(hv::GraspWindow::exponential(0.5), hv::GraspWindowMean::probs);
  (void)p.push({0.f, 0.f});
  const auto m = p.push({std::log(3.f), 0.f});
  EXPECT_NEAR(m[0], std::log(0.625f), 1e-6);
  EXPECT_NEAR(m[1], std::log(0.375f), 1e-6);
  // alpha 1 keeps only the latest frame
  hv::GraspSmoother last(hv::GraspWindow::exponential(1.0));
  (void)last.push({9.f, 9.f});
  EXPECT_EQ(last.push({1.f, 2.f}), (std::vector<float>{1.f, 2.f}));
  EXPECT_THROW((void)hv::GraspWindow::exponential(0.0), std::invalid_argument);
  EXPECT_THROW((void)hv::GraspWindow::exponential(1.5), std::invalid_argument);
  EXPECT_EQ(hv::GraspWindow::exponential(0.05).name(), "e0.05");
  EXPECT_EQ(hv::GraspWindow(15).name(), "15");
  EXPECT_FALSE(hv::GraspWindow(15) == hv::GraspWindow::exponential(0.125));
}

TEST(GraspSmootherTest, ThresholdsApplyToTheMeanLogits) {
  hv::LandmarkNetSpec spec;
  spec.format = hv::kGraspModelFormat;
  spec.classes = {"bottle", "cube"};
  spec.thresholds = {4.f, 4.f};
  const hv::GraspClassifier clf(hv::LandmarkNet::create(spec));
  hv::GraspSmoother s(2);
  EXPECT_EQ(clf.decide(s.push({5.f, 0.f})).name, "bottle");  // 5 >= 4
  const auto r = clf.decide(s.push({2.f, 0.f}));              // mean 3.5 < 4: unsure
  EXPECT_EQ(r.name, "none");
  EXPECT_FLOAT_EQ(r.logit, 3.5f);
  EXPECT_EQ(clf.decide(s.push({6.f, 0.f})).name, "bottle");  // mean 4
}
