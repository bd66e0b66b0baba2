// Session input normalisation: running statistics with a prior, apply modes, parameter errors, and a
// normalising LandmarkNet (storage, load errors, invariance to a session-wide shift / scale), and the
// service's per-hand GraspTracker updating the statistics causally.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "hand_frame.hpp"
#include "hoi/grasp_classifier.hpp"
#include "input_norm.hpp"
#include "run_hoi.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;
using hv::InputNorm;
using hv::InputNormMode;

namespace {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(InputNorm, PriorWeightUpdateAndApply) {
  // prior mean (1, 2), var (4, 0) counted as 2 frames; one frame (4, 2):
  // mean = (2 * 1 + 4) / 3 = 2; M2 = 2 * 4 + (4 - 1) * (4 - 2) = 14, var = 14 / 3; feature 2 unchanged
  InputNorm n(InputNormMode::standard, {{1.0, 2.0}, {4.0, 0.0}}, 2.0);
  EXPECT_DOUBLE_EQ(n.weight(), 2.0);
  EXPECT_DOUBLE_EQ(n.mean()[0], 1.0);
  EXPECT_DOUBLE_EQ(n.var()[0], 4.0);
  n.update({4.f, 2.f});
  EXPECT_DOUBLE_EQ(n.weight(), 3.0);
  EXPECT_DOUBLE_EQ(n.mean()[0], 2.0);
  EXPECT_DOUBLE_EQ(n.mean()[1], 2.0);
  EXPECT_NEAR(n.var()[0], 14.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(n.var()[1], 0.0);
  const auto y = n.apply({5.f, 3.f});
  EXPECT_NEAR(y[0], 3.0 / std::sqrt(14.0 / 3.0 + InputNorm::kDefaultEps), 1e-6);
  EXPECT_NEAR(y[1], 1.0 / std::sqrt(InputNorm::kDefaultEps), 1e-3);  // a constant feature: eps keeps it finite
}

TEST(InputNorm, CentreAndOffModes) {
  InputNorm c(InputNormMode::centre, {{1.0, 2.0}, {4.0, 9.0}}, 1.0);
  c.update({3.f, 2.f});  // mean (2, 2)
  const auto y = c.apply({5.f, 3.f});
  EXPECT_FLOAT_EQ(y[0], 3.f);  // mean only, no scale
  EXPECT_FLOAT_EQ(y[1], 1.f);
  InputNorm off(InputNormMode::off, {{1.0}, {4.0}}, 1.0);
  EXPECT_FLOAT_EQ(off.apply({7.f})[0], 7.f);
}

TEST(InputNorm, ZeroPriorIsTheSessionsOwnStatistics) {
  InputNorm n(InputNormMode::standard, {{100.0}, {100.0}}, 0.0);
  n.update({0.f});
  EXPECT_DOUBLE_EQ(n.mean()[0], 0.0);  // the first frame alone
  EXPECT_DOUBLE_EQ(n.var()[0], 0.0);
  n.update({2.f});
  EXPECT_DOUBLE_EQ(n.mean()[0], 1.0);
  EXPECT_DOUBLE_EQ(n.var()[0], 1.0);  // population variance
  // equals feature_stats of the same rows, in any order
  const std::vector<std::vector<float>> rows{{1.f, -2.f}, {4.f, 0.5f}, {0.f, 3.f}, {2.5f, 1.f}};
  const auto s = hv::feature_stats(rows);
  InputNorm a(InputNormMode::standard, {{0.0, 0.0}, {0.0, 0.0}}, 0.0), b = a;
  for (const auto& r : rows) a.update(r);
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) b.update(*it);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(a.mean()[i], s.mean[i], 1e-12);
    EXPECT_NEAR(a.var()[i], s.var[i], 1e-12);
    EXPECT_NEAR(b.var()[i], s.var[i], 1e-12);
  }
  EXPECT_NEAR(s.mean[0], 1.875, 1e-12);
  EXPECT_NEAR(s.var[0], (0.765625 + 4.515625 + 3.515625 + 0.390625) / 4.0, 1e-12);
}

TEST(InputNorm, BadParametersGiveClearErrors) {
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{1.0, 2.0}, {1.0}}, 1.0); }).find("same number"), std::string::npos);
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{}, {}}, 1.0); }).find("> 0"), std::string::npos);
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{1.0}, {1.0}}, -1.0); }).find("prior weight"), std::string::npos);
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{1.0}, {1.0}}, std::nan("")); }).find("prior weight"), std::string::npos);
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{1.0}, {1.0}}, 1.0, 0.0); }).find("eps"), std::string::npos);
  EXPECT_NE(error_of([] { InputNorm(InputNormMode::centre, {{1.0}, {-1.0}}, 1.0); }).find("var >= 0"), std::string::npos);
  InputNorm n(InputNormMode::standard, {{1.0, 2.0}, {1.0, 1.0}}, 1.0);
  EXPECT_NE(error_of([&] { n.update({1.f}); }).find("expected 2 features, found 1"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)n.apply({1.f, 2.f, 3.f}); }).find("expected 2 features, found 3"), std::string::npos);
  EXPECT_EQ(error_of([] { (void)hv::parse_input_norm_mode("scale", "--input-norm"); }),
            "--input-norm 'scale': expected off, centre or standard");
  EXPECT_EQ(hv::parse_input_norm_mode("centre", "x"), InputNormMode::centre);
  EXPECT_EQ(hv::to_string(InputNormMode::standard), "standard");
  EXPECT_THROW((void)hv::feature_stats({}), std::invalid_argument);
  EXPECT_THROW((void)hv::feature_stats({{1.f}, {1.f, 2.f}}), std::invalid_argument);
}

namespace {

struct NormNetTest : testing::Test {
  fs::path dir = fs::temp_directory_path() / ("test_hoi_input_norm_" + std::to_string(::getpid()));
  void SetUp() override { hv::set_torch_threads(1); }
  void TearDown() override { fs::remove_all(dir); }
  /// Two sessions of hands of 2 classes (class c: fingers spread by c), session 2 shifted and scaled.
  static void data(std::vector<hv::HandLandmarks>& x, std::vector<std::size_t>& y, std::vector<int>& s) {
    for (int n = 0; n < 40; ++n) {
      hv::HandLandmarks h{};
      const auto c = static_cast<std::size_t>(n % 2);
      for (std::size_t i = 0; i < 21; ++i) {
        const auto t = float(n), k = float(i);  // a spread of about 0.2 per coordinate (var >> eps)
        h[i] = {0.3f + 0.02f * k * (1.f + 0.3f * float(c)) + 0.2f * std::sin(1.3f * t + k),
                0.5f + 0.2f * std::cos(0.7f * t + 2.f * k), 0.2f * std::sin(0.9f * t + 3.f * k)};
      }
      x.push_back(h);
      y.push_back(c);
      s.push_back(n < 20 ? 1 : 2);
    }
  }
  static hv::LandmarkNet train(InputNormMode mode, const std::string& transform = "none") {
    hv::LandmarkNetSpec spec;
    spec.format = hv::kGraspModelFormat;
    spec.arch = "mlp";
    spec.classes = {"a", "b"};
    spec.transform = transform;
    spec.input_norm = mode;
    spec.norm_prior = 7.0;
    hv::LandmarkTrainConfig cfg;
    cfg.epochs = 2;
    cfg.threads = 1;
    std::vector<hv::HandLandmarks> x;
    std::vector<std::size_t> y;
    std::vector<int> s;
    data(x, y, s);
    return hv::LandmarkNet::train(spec, x, y, cfg, s);
  }
  nlohmann::json meta() const {
    std::ifstream in(dir / "meta.json");
    return nlohmann::json::parse(in);
  }
  void write_meta(const nlohmann::json& j) const { std::ofstream(dir / "meta.json") << j.dump(); }
};

}  // namespace

TEST_F(NormNetTest, StoresThePooledTrainingStatisticsAndRoundTrips) {
  const auto net = train(InputNormMode::standard, "palm");
  net.save(dir);
  const auto j = meta();
  ASSERT_TRUE(j.contains("input_norm"));
  EXPECT_EQ(j["input_norm"]["mode"], "standard");
  EXPECT_EQ(j["input_norm"]["prior_weight"], 7.0);
  EXPECT_EQ(j["version"], 2);
  // the prior = statistics of all (un-augmented) transformed training frames
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  std::vector<int> s;
  data(x, y, s);
  std::vector<std::vector<float>> rows;
  for (const auto& h : x) {
    const auto t = hv::transform_hand(h, "palm");
    std::vector<float> f;
    for (const auto& p : t) f.insert(f.end(), p.begin(), p.end());
    rows.push_back(f);
  }
  const auto stats = hv::feature_stats(rows);
  const auto prior = j["input_norm"]["prior"][0];
  for (std::size_t i = 0; i < 63; ++i) {
    EXPECT_NEAR(prior["mean"][i].get<double>(), stats.mean[i], 1e-6);
    EXPECT_NEAR(prior["var"][i].get<double>(), stats.var[i], 1e-6);
  }
  const auto back = hv::LandmarkNet::load(dir, hv::kGraspModelFormat);
  EXPECT_TRUE(back.normalises());
  EXPECT_EQ(back.spec().norm_prior, 7.0);
  auto s1 = net.norm_state(), s2 = back.norm_state();
  const auto a = net.logits(x, s1), b = back.logits(x, s2);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < 2; ++c) EXPECT_NEAR(a[i][c], b[i][c], 1e-5);
  EXPECT_DOUBLE_EQ(s1.front().weight(), 7.0 + 40.0);  // every frame added once
  // the stateless logits use the prior: equal to a fresh state that is not updated
  auto fresh = back.norm_state();
  const auto p = back.logits(x), q = back.logits(x, fresh, false);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_FLOAT_EQ(p[i][0], q[i][0]);
  EXPECT_DOUBLE_EQ(fresh.front().weight(), 7.0);
}

TEST_F(NormNetTest, SessionStatisticsRemoveASessionWideShiftAndScale) {
  // on the raw coordinates (transform none), a session seen through another camera mapping gives the
  // same normalised input, so the same logits: "standard" removes x -> a x + c per coordinate,
  // "centre" a shift x -> x + c
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  std::vector<int> s;
  data(x, y, s);
  auto mapped = [&](float ax, float ay, float az) {
    auto out = x;
    for (auto& h : out)
      for (auto& p : h) p = {ax * p[0] + 0.2f, ay * p[1] - 0.1f, az * p[2] + 0.05f};
    return out;
  };
  for (auto mode : {InputNormMode::standard, InputNormMode::centre}) {
    const auto net = train(mode);
    const auto moved = mode == InputNormMode::standard ? mapped(1.5f, 0.8f, 2.0f) : mapped(1.f, 1.f, 1.f);
    auto sa = net.session_state(x), sb = net.session_state(moved);
    const auto a = net.logits(x, sa, false), b = net.logits(moved, sb, false);
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t c = 0; c < 2; ++c) EXPECT_NEAR(a[i][c], b[i][c], 1e-2) << hv::to_string(mode) << " frame " << i;
  }
  hv::LandmarkNetSpec spec;
  spec.classes = {"a", "b"};
  const auto off = hv::LandmarkNet::create(spec);
  EXPECT_FALSE(off.normalises());
  EXPECT_TRUE(off.norm_state().empty());
}

TEST_F(NormNetTest, TrackerUpdatesTheStatisticsCausallyLikeEvalAndKeepsThemOnReset) {
  // the service's per-hand tracker: the same logits as the causal eval path, then the window mean
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  std::vector<int> s;
  data(x, y, s);
  const hv::GraspClassifier clf(train(InputNormMode::standard));
  auto state = clf.net().norm_state();
  const auto causal = clf.net().logits(x, state);
  hv::GraspTracker single(clf, 1), window(clf, 3);
  hv::GraspSmoother smoother(3);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == 20) {  // a hand out of sight: a new window, the same session statistics
      window.reset();
      smoother.reset();
    }
    const auto a = single.push(x[i]), b = window.push(x[i]);
    EXPECT_NEAR(a.logit, clf.decide(causal[i]).logit, 1e-5) << "frame " << i;
    EXPECT_NEAR(b.logit, clf.decide(smoother.push(causal[i])).logit, 1e-5) << "frame " << i;
  }
  EXPECT_DOUBLE_EQ(window.norm_state().front().weight(), 7.0 + 40.0);
  // frame 5 is normalised by the training statistics and the 6 frames so far, not by the prior alone
  auto prior = clf.net().norm_state();
  EXPECT_NE(clf.net().logits({x[5]}, prior, false).front(), causal[5]);
  // a model without normalisation: the tracker is the stateless classifier
  const hv::GraspClassifier plain(train(InputNormMode::off));
  hv::GraspTracker t(plain, 1);
  EXPECT_TRUE(t.norm_state().empty());
  for (std::size_t i = 0; i < 5; ++i) EXPECT_FLOAT_EQ(t.push(x[i]).logit, plain.classify(x[i]).logit);
}

TEST_F(NormNetTest, LoadErrorsNameTheFieldAndOldModelsAreOff) {
  train(InputNormMode::centre).save(dir);
  const auto good = meta();
  auto expect_error = [&](nlohmann::json j, const std::string& needle) {
    write_meta(j);
    const auto e = error_of([&] { (void)hv::LandmarkNet::load(dir, hv::kGraspModelFormat); });
    EXPECT_NE(e.find(needle), std::string::npos) << e;
  };
  auto j = good;
  j["input_norm"]["mode"] = "scale";
  expect_error(j, "field 'input_norm.mode': expected \"off\", \"centre\" or \"standard\", found \"scale\"");
  j = good;
  j["input_norm"]["prior_weight"] = -1;
  expect_error(j, "field 'input_norm.prior_weight': expected a number of frames >= 0");
  j = good;
  j["input_norm"]["prior"].push_back(j["input_norm"]["prior"][0]);
  expect_error(j, "field 'input_norm.prior': expected 1 entries {mean, var} (one per member)");
  j = good;
  j["input_norm"]["prior"][0]["var"][3] = -0.5;
  expect_error(j, "field 'input_norm.prior[0].var': expected 63 finite numbers >= 0");
  j = good;
  j["input_norm"]["prior"][0]["mean"].erase(0);
  expect_error(j, "field 'input_norm.prior[0].mean': expected 63 finite numbers");
  j = good;
  j["input_norm"] = "standard";
  expect_error(j, "field 'input_norm': expected an object");
  j = good;
  j.erase("input_norm");  // an older model: no field = off
  write_meta(j);
  EXPECT_FALSE(hv::LandmarkNet::load(dir, hv::kGraspModelFormat).normalises());
}

TEST_F(NormNetTest, TrainingAndCombineErrors) {
  hv::LandmarkNetSpec spec;
  spec.format = hv::kGraspModelFormat;
  spec.classes = {"a", "b"};
  spec.input_norm = InputNormMode::standard;
  std::vector<hv::HandLandmarks> x;
  std::vector<std::size_t> y;
  std::vector<int> s;
  data(x, y, s);
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = 1;
  cfg.threads = 1;
  EXPECT_NE(error_of([&] { (void)hv::LandmarkNet::train(spec, x, y, cfg); }).find("session of every training frame"), std::string::npos);
  auto with_dist = spec;
  with_dist.features = "xyz+dist";
  EXPECT_NE(error_of([&] { (void)hv::LandmarkNet::train(with_dist, x, y, cfg, s); }).find("needs xyz features"), std::string::npos);
  std::vector<hv::LandmarkNet> parts;
  parts.push_back(train(InputNormMode::standard));
  parts.push_back(train(InputNormMode::centre));
  EXPECT_NE(error_of([&] { (void)hv::LandmarkNet::combine(std::move(parts)); }).find("input_norm 'centre' differs from 'standard'"), std::string::npos);
  std::vector<hv::LandmarkNet> same;
  same.push_back(train(InputNormMode::standard, "palm"));
  same.push_back(train(InputNormMode::standard));
  const auto both = hv::LandmarkNet::combine(std::move(same));
  both.save(dir);
  const auto back = hv::LandmarkNet::load(dir, hv::kGraspModelFormat);
  EXPECT_EQ(back.norm_state().size(), 2u);  // each member keeps its own statistics
  EXPECT_EQ(meta()["input_norm"]["prior"].size(), 2u);
}

TEST(HoiInputNormCli, OptionErrors) {
  const auto bad = hv::test::run_hoi("train --data /nonexistent --classes a,b --out /tmp/x --input-norm scale");
  EXPECT_NE(bad.first, 0);
  EXPECT_NE(bad.second.find("--input-norm 'scale': expected off, centre or standard"), std::string::npos) << bad.second;
  const auto prior = hv::test::run_hoi("train --data /nonexistent --classes a,b --out /tmp/x --norm-prior 10");
  EXPECT_NE(prior.first, 0);
  EXPECT_NE(prior.second.find("--norm-prior needs --input-norm centre or standard"), std::string::npos) << prior.second;
  const auto neg = hv::test::run_hoi("train --data /nonexistent --classes a,b --out /tmp/x --input-norm centre --norm-prior -3");
  EXPECT_NE(neg.second.find("--norm-prior '-3': expected a number of frames"), std::string::npos) << neg.second;
}

TEST(HoiInputNormCli, EvalIsCausalInTheSeededOrderAndReportsTheWholeSessionDiagnostic) {
  const fs::path d = fs::temp_directory_path() / ("test_hoi_input_norm_cli_" + std::to_string(::getpid()));
  const std::string g = HRC_SHARED_DATA_DIR "/grasping-patterns";
  const auto t = hv::test::run_hoi("train --data " + g + " --classes bottle,cube --sessions 1 --arch mlp --epochs 1 " +
                                   "--transform palm --input-norm standard --norm-prior 50 --threads 1 --out " + (d / "m").string());
  ASSERT_EQ(t.first, 0) << t.second;
  nlohmann::json r[2], dump[2];
  for (int k = 0; k < 2; ++k) {
    const auto rep = d / ("r" + std::to_string(k) + ".json"), dmp = d / ("d" + std::to_string(k) + ".json");
    const auto e = hv::test::run_hoi("eval --model " + (d / "m").string() + " --test " + g + " --sessions 2 --vote 1,3 " +
                                     "--stream-orders 2 --threads 1 --stream-seed " + std::to_string(k + 1) +
                                     " --report " + rep.string() + " --dump " + dmp.string());
    ASSERT_EQ(e.first, 0) << e.second;
    EXPECT_NE(e.second.find("non-causal diagnostic with the whole session's statistics"), std::string::npos) << e.second;
    r[k] = nlohmann::json::parse(std::ifstream(rep));
    dump[k] = nlohmann::json::parse(std::ifstream(dmp));
  }
  const auto& n = r[0]["input_norm"];
  EXPECT_EQ(n["mode"], "standard");
  EXPECT_EQ(n["prior_weight"], 50.0);
  EXPECT_EQ(n["causal_order_seed"], 1);
  EXPECT_EQ(r[1]["input_norm"]["causal_order_seed"], 2);
  EXPECT_EQ(n["noncausal_whole_session_stats"]["votes"].size(), 2u);
  // the whole-session statistics do not depend on the order; the causal ones do
  EXPECT_NEAR(n["noncausal_whole_session_stats"]["argmax_accuracy"].get<double>(),
              r[1]["input_norm"]["noncausal_whole_session_stats"]["argmax_accuracy"].get<double>(), 1e-12);
  EXPECT_NE(dump[0]["logits"], dump[1]["logits"]);
  fs::remove_all(d);
}
