#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "contact/contact_model.hpp"
#include "hrc/ml/metrics.hpp"

namespace fs = std::filesystem;
namespace ft = hrc::force_torque;

namespace {

struct ContactModelTest : testing::Test {
  fs::path dir = fs::temp_directory_path() / ("test_contact_model_" + std::to_string(::getpid()));
  void SetUp() override { ft::set_torch_threads(1); }
  void TearDown() override { fs::remove_all(dir); }

  static std::vector<float> ramp_window(std::size_t steps) {
    std::vector<float> w(steps * ft::kChannels);
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = static_cast<float>(i % 17) * 0.1f;
    return w;
  }
  static void rewrite_meta(const fs::path& file, const std::string& from, const std::string& to) {
    std::ifstream in(file);
    std::string s((std::istreambuf_iterator<char>(in)), {});
    s.replace(s.find(from), from.size(), to);
    std::ofstream(file) << s;
  }
  /// The ModelError message of loading `dir`; a failure if it loads.
  std::string load_error() const {
    try {
      (void)ft::ContactModel::load(dir);
    } catch (const ft::ModelError& e) {
      return e.what();
    }
    ADD_FAILURE() << "the model in " << dir << " loaded";
    return {};
  }
};

}  // namespace

TEST_F(ContactModelTest, PaperNetworkShape) {
  const auto m = ft::ContactModel::create(ft::ModelSpec{});
  EXPECT_EQ(m.output_shape(3), (std::vector<std::int64_t>{3, 4}));
  // 260*64+64 + 64*32+32 + 32*32+32 + 32*4+4
  EXPECT_EQ(m.parameter_count(), 19972u);
}

TEST_F(ContactModelTest, CnnShape) {
  ft::ModelSpec s;
  s.arch = "cnn";
  s.window = 50;
  const auto m = ft::ContactModel::create(s);
  EXPECT_EQ(m.output_shape(2), (std::vector<std::int64_t>{2, 4}));
  const auto p = m.predict({ramp_window(50)});
  ASSERT_EQ(p.size(), 1u);
  float sum = 0;
  for (float v : p[0]) sum += v;
  EXPECT_NEAR(sum, 1.0f, 1e-5);
}

TEST_F(ContactModelTest, SaveLoadRoundTrip) {
  const auto m = ft::ContactModel::create(ft::ModelSpec{}, 42);
  m.save(dir);
  const auto back = ft::ContactModel::load(dir);
  EXPECT_EQ(back.spec().arch, "paper");
  EXPECT_EQ(back.spec().window, 20u);
  EXPECT_EQ(back.spec().classes, ft::contact_class_names());
  const auto a = m.predict({ramp_window(20)});
  const auto b = back.predict({ramp_window(20)});
  for (std::size_t c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(a[0][c], b[0][c]);
}

TEST_F(ContactModelTest, MissingModelNamesPath) {
  try {
    (void)ft::ContactModel::load(dir / "nope");
    FAIL();
  } catch (const ft::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
  fs::create_directories(dir);
  EXPECT_THROW((void)ft::ContactModel::load(dir), ft::ModelError);  // no meta.json
}

TEST_F(ContactModelTest, IncompatibleWindowIsReported) {
  ft::ContactModel::create(ft::ModelSpec{}).save(dir);
  rewrite_meta(dir / "meta.json", "\"window\": 20", "\"window\": 30");
  {
    const std::string msg = load_error();
    EXPECT_NE(msg.find("weights.pt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("13x30"), std::string::npos) << msg;
  }
}

TEST_F(ContactModelTest, WrongFieldIsReported) {
  ft::ContactModel::create(ft::ModelSpec{}).save(dir);
  rewrite_meta(dir / "meta.json", "\"arch\": \"paper\"", "\"arch\": \"lstm\"");
  {
    const std::string msg = load_error();
    EXPECT_NE(msg.find("meta.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'arch'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("lstm"), std::string::npos) << msg;
  }
}

TEST_F(ContactModelTest, TinyTrainingBeatsChanceOnUnseenUser) {
  const auto all = ft::load_windows_csv(HRC_SHARED_DATA_DIR "/contact-primitives/Mar.csv");
  std::vector<ft::LabelledWindow> train;
  for (std::size_t i = 0; i < all.size(); i += 2) train.push_back(all[i]);
  const auto test = ft::load_windows_csv(HRC_SHARED_DATA_DIR "/contact-primitives/Ru.csv");
  ft::TrainConfig cfg;
  cfg.epochs = 15;
  cfg.threads = 1;
  const auto m = ft::ContactModel::train(ft::ModelSpec{}, train, cfg);
  hrc::ml::ConfusionMatrix cm(m.spec().classes);
  const auto p = m.predict(test);
  for (std::size_t i = 0; i < test.size(); ++i) cm.add_probs(test[i].label, p[i]);
  EXPECT_GT(cm.report().accuracy, 0.5);  // chance is 0.25
}

TEST_F(ContactModelTest, EnsemblePredictsTheMeanOfItsMembersSoftmax) {
  const std::vector<std::vector<float>> windows{ramp_window(20), std::vector<float>(20 * ft::kChannels, 0.3f)};
  auto a = ft::ContactModel::create(ft::ModelSpec{}, 1);
  auto b = ft::ContactModel::create(ft::ModelSpec{}, 2);
  auto c = ft::ContactModel::create(ft::ModelSpec{}, 3);
  const auto pa = a.predict(windows), pb = b.predict(windows), pc = c.predict(windows);
  ASSERT_NE(pa[0][0], pb[0][0]);  // different seeds, different members
  std::vector<ft::ContactModel> members;
  members.push_back(std::move(a));
  members.push_back(std::move(b));
  members.push_back(std::move(c));
  const auto e = ft::ContactModel::combine(std::move(members));
  EXPECT_EQ(e.members(), 3u);
  EXPECT_EQ(e.parameter_count(), 3u * 19972u);
  EXPECT_EQ(e.output_shape(2), (std::vector<std::int64_t>{2, 4}));
  const auto pe = e.predict(windows);
  for (std::size_t w = 0; w < windows.size(); ++w) {
    float sum = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_NEAR(pe[w][k], (pa[w][k] + pb[w][k] + pc[w][k]) / 3.0f, 1e-6f) << "window " << w << " class " << k;
      sum += pe[w][k];
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
  }
  // one model directory, one weights file; loads back as the same ensemble
  e.save(dir);
  EXPECT_TRUE(fs::exists(dir / "weights.pt"));
  const auto back = ft::ContactModel::load(dir);
  EXPECT_EQ(back.members(), 3u);
  const auto pl = back.predict(windows);
  for (std::size_t w = 0; w < windows.size(); ++w)
    for (std::size_t k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(pl[w][k], pe[w][k]);
}

TEST_F(ContactModelTest, EnsembleWithMissingMemberIsReported) {
  std::vector<ft::ContactModel> members;
  members.push_back(ft::ContactModel::create(ft::ModelSpec{}, 1));
  members.push_back(ft::ContactModel::create(ft::ModelSpec{}, 2));
  ft::ContactModel::combine(std::move(members)).save(dir);
  rewrite_meta(dir / "meta.json", "\"members\": 2", "\"members\": 3");
  {
    const std::string msg = load_error();
    EXPECT_NE(msg.find("weights.pt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("member_2"), std::string::npos) << msg;
  }
  rewrite_meta(dir / "meta.json", "\"members\": 3", "\"members\": 0");
  {
    const std::string msg = load_error();
    EXPECT_NE(msg.find("meta.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'members'"), std::string::npos) << msg;
  }
}

TEST_F(ContactModelTest, CombineRejectsDifferentSpecs) {
  ft::ModelSpec longer;
  longer.window = 30;
  std::vector<ft::ContactModel> members;
  members.push_back(ft::ContactModel::create(ft::ModelSpec{}, 1));
  members.push_back(ft::ContactModel::create(longer, 2));
  try {
    (void)ft::ContactModel::combine(std::move(members));
    FAIL();
  } catch (const ft::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("input shape"), std::string::npos) << e.what();
  }
}

TEST_F(ContactModelTest, SingleNetworkVersion1ModelStillLoads) {
  const auto m = ft::ContactModel::create(ft::ModelSpec{}, 7);
  m.save(dir);
  rewrite_meta(dir / "meta.json", "\"version\": 2", "\"version\": 1");
  const auto back = ft::ContactModel::load(dir);
  EXPECT_EQ(back.members(), 1u);
  EXPECT_FLOAT_EQ(back.predict({ramp_window(20)})[0][2], m.predict({ramp_window(20)})[0][2]);
}

TEST_F(ContactModelTest, FirstSampleBaselineRemovesAStaticOffset) {
  ft::ModelSpec s;
  s.baseline = "first";
  const auto m = ft::ContactModel::create(s, 4);
  auto w = ramp_window(20);
  auto shifted = w;
  for (std::size_t i = 0; i < shifted.size(); ++i) shifted[i] += 3.0f + static_cast<float>(i % ft::kChannels);
  const auto p = m.predict({w, shifted});
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(p[0][k], p[1][k], 1e-5f);
  const auto plain = ft::ContactModel::create(ft::ModelSpec{}, 4).predict({w, shifted});
  EXPECT_GT(std::abs(plain[0][0] - plain[1][0]) + std::abs(plain[0][1] - plain[1][1]), 1e-4f);
  m.save(dir);
  EXPECT_EQ(ft::ContactModel::load(dir).spec().baseline, "first");
}
