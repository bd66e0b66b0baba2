// Threshold calibration through the grasp window: the contiguous calibration split, the window means,
// thresholds on a synthetic set, meta.json thresholds_window (round trip, load errors), the service's
// mismatch warning and the hrc-hoi train --calib-window option.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "calibration.hpp"
#include "hoi/grasp_calibration.hpp"
#include "hoi/grasp_classifier.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;

namespace {

using Rows = std::vector<std::vector<float>>;

std::vector<std::string> ids(std::initializer_list<std::pair<const char*, std::size_t>> runs) {
  std::vector<std::string> out;
  for (const auto& [id, n] : runs) out.insert(out.end(), n, id);
  return out;
}

/// A 2-class set of three recordings: object 0, object 1, a negative object (truth -1). Every 4th
/// frame of a known object is confidently wrong (logit -2 for its class); the others are sure (2).
/// The negative object's frames lean to class 0 (0.5).
struct Synthetic {
  Rows logits;
  std::vector<int> truth;
  std::vector<std::string> recording;
  Synthetic() {
    for (int c : {0, 1}) {
      for (int i = 0; i < 20; ++i) {
        std::vector<float> row{0.f, 0.f};
        row[static_cast<std::size_t>(c)] = i % 4 == 3 ? -2.f : 2.f;
        logits.push_back(row);
        truth.push_back(c);
        recording.push_back("object" + std::to_string(c));
      }
    }
    for (int i = 0; i < 20; ++i) {
      logits.push_back({0.5f, 0.f});
      truth.push_back(-1);
      recording.push_back("negative");
    }
  }
};

/// Fraction of the rows of class c whose thresholded answer is c.
double recall(const Rows& rows, const std::vector<int>& truth, int c, const std::vector<float>& thresholds) {
  std::size_t n = 0, hit = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (truth[i] != c) continue;
    ++n;
    const auto k = hrc::ml::apply_thresholds(rows[i], thresholds);
    hit += k && *k == static_cast<std::size_t>(c) ? 1 : 0;
  }
  return n ? double(hit) / double(n) : 0.0;
}

}  // namespace

TEST(TailSplitTest, LastFractionOfEveryRecordingHandComputed) {
  // a: 10 frames -> last 2 (20 %); b: 5 -> round(1.0) = 1; c: 2 -> round(0.4) = 0; a again: a new recording
  const auto s = hv::tail_split(ids({{"a", 10}, {"b", 5}, {"c", 2}, {"a", 3}}), 0.2);
  EXPECT_EQ(s.calib, (std::vector<std::size_t>{8, 9, 14, 19}));
  EXPECT_EQ(s.train, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 13, 15, 16, 17, 18}));
  const auto none = hv::tail_split(ids({{"a", 4}}), 0.0);
  EXPECT_TRUE(none.calib.empty());
  EXPECT_EQ(hv::tail_split(ids({{"a", 4}}), 1.0).calib, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_THROW((void)hv::tail_split(ids({{"a", 4}}), 1.5), std::invalid_argument);
  EXPECT_THROW((void)hv::tail_split(ids({{"a", 4}}), -0.1), std::invalid_argument);
}

TEST(WindowMeansTest, RestartedAtEverySegmentHandComputed) {
  const Rows rows = {{2, 0}, {0, 2}, {4, 0}, {6, 0}, {0, 4}};
  const auto m = hv::window_means(rows, {"a", "a", "a", "b", "b"}, 2);
  EXPECT_EQ(m, (Rows{{2, 0}, {1, 1}, {2, 1}, {6, 0}, {3, 2}}));
  EXPECT_EQ(hv::window_means(rows, {"a", "a", "a", "b", "b"}, 1), rows);
  EXPECT_THROW((void)hv::window_means(rows, {"a"}, 2), std::invalid_argument);
  // exponential, alpha 0.5: m = m + 0.5 (x - m), started again at the first row of "b"
  const auto e = hv::window_means(rows, {"a", "a", "a", "b", "b"}, hv::GraspWindow::exponential(0.5));
  EXPECT_EQ(e, (Rows{{2, 0}, {1, 1}, {2.5f, 0.5f}, {6, 0}, {3, 2}}));
}

TEST(WindowCalibrationTest, OccasionalWrongFramesLowerTheWindowThresholds) {
  const Synthetic d;
  const auto single = hv::threshold_values(hv::calibrate_thresholds(d.logits, d.truth, 2, 0.9));
  const auto means = hv::window_means(d.logits, d.recording, 4);
  const auto window = hv::threshold_values(hv::calibrate_thresholds(means, d.truth, 2, 0.9));
  // single frames: the sure frames (2) are the positives; window of 4: one wrong frame in almost
  // every window -> (3 * 2 - 2) / 4 = 1, still above the negative object's 0.5
  EXPECT_FLOAT_EQ(single[0], 2.f);
  EXPECT_FLOAT_EQ(window[0], 1.f);
  EXPECT_LT(window[1], single[1]);
  // the single-frame thresholds reject most windowed frames of the known objects; the window ones
  // keep the calibrated recall, and both reject the negative object
  EXPECT_LT(recall(means, d.truth, 0, single), 0.2);
  EXPECT_GE(recall(means, d.truth, 0, window), 0.9);
  for (std::size_t i = 40; i < means.size(); ++i) EXPECT_FALSE(hrc::ml::apply_thresholds(means[i], window)) << i;
}

TEST(WindowCalibrationTest, TailOfEveryRecordingThroughTheWindow) {
  const Synthetic d;
  const auto s = hv::tail_split(d.recording, 0.4);  // the last 8 frames of each recording
  ASSERT_EQ(s.calib.size(), 24u);
  EXPECT_EQ(s.calib.front(), 12u);
  Rows rows;
  std::vector<int> truth;
  std::vector<std::string> seg;
  for (auto i : s.calib) {
    rows.push_back(d.logits[i]);
    truth.push_back(d.truth[i]);
    seg.push_back(d.recording[i]);
  }
  // frames 12..19 of object 0: sure, sure, sure, wrong, ...: the window restarts at frame 12
  const auto means = hv::window_means(rows, seg, 4);
  EXPECT_EQ(means[0], (std::vector<float>{2, 0}));
  EXPECT_EQ(means[3], (std::vector<float>{1, 0}));
  EXPECT_FLOAT_EQ(hv::threshold_values(hv::calibrate_thresholds(means, truth, 2, 0.9))[0], 1.f);
}

namespace {

struct ThresholdsWindowTest : testing::Test {
  fs::path dir = fs::temp_directory_path() / ("test_hoi_calibration_" + std::to_string(::getpid()));
  hv::LandmarkNetSpec spec = [] {
    hv::LandmarkNetSpec s;
    s.format = hv::kGraspModelFormat;
    s.classes = {"bottle", "cube"};
    s.thresholds = {1.f, 2.f};
    return s;
  }();
  void SetUp() override { hv::set_torch_threads(1); }
  void TearDown() override { fs::remove_all(dir); }

  /// Saves a model, then sets (or with value "" removes) meta.json thresholds_window.
  void save_with(const std::string& value) {
    hv::LandmarkNet::create(spec).save(dir);
    std::ifstream in(dir / "meta.json");
    auto j = nlohmann::json::parse(in);
    in.close();
    if (value.empty()) {
      j.erase("thresholds_window");
    } else {
      j["thresholds_window"] = nlohmann::json::parse(value);
    }
    std::ofstream(dir / "meta.json") << j.dump(2);
  }
};

}  // namespace

TEST_F(ThresholdsWindowTest, MetaRoundTripAndOlderModels) {
  spec.thresholds_window = 15;
  hv::LandmarkNet::create(spec).save(dir);
  EXPECT_EQ(hv::GraspClassifier::load(dir).net().spec().thresholds_window, 15u);
  save_with("");  // written before the field existed: single frames
  EXPECT_EQ(hv::GraspClassifier::load(dir).net().spec().thresholds_window, 1u);
  EXPECT_EQ(hv::GraspClassifier::load(dir).net().spec().thresholds_window_alpha, 0.0);
  spec.thresholds_window_alpha = 0.1;  // exponential: stored, and absent for a box
  hv::LandmarkNet::create(spec).save(dir);
  const auto loaded = hv::GraspClassifier::load(dir);
  const auto& back = loaded.net().spec();
  EXPECT_DOUBLE_EQ(back.thresholds_window_alpha, 0.1);
  EXPECT_EQ(hv::thresholds_window(back), hv::GraspWindow::exponential(0.1));
  std::ifstream in(dir / "meta.json");
  auto j = nlohmann::json::parse(in);
  in.close();
  for (const char* bad : {"0", "1.5", "-0.1", "\"0.1\""}) {
    j["thresholds_window_alpha"] = nlohmann::json::parse(bad);
    std::ofstream(dir / "meta.json") << j.dump(2);
    try {
      (void)hv::GraspClassifier::load(dir);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const hv::ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("'thresholds_window_alpha'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("(0, 1]"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ThresholdsWindowTest, BadValueIsALoadErrorNamingTheFieldAndRange) {
  for (const char* bad : {"0", "101", "-3", "2.5", "\"15\"", "null"}) {
    save_with(bad);
    try {
      (void)hv::GraspClassifier::load(dir);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const hv::ModelError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'thresholds_window'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("1..100"), std::string::npos) << msg;
    }
  }
}

TEST(ThresholdsWindowMismatchTest, WarnsOnlyWhenTheWindowsDiffer) {
  hv::LandmarkNetSpec s;
  s.thresholds = {1.f, 2.f};
  s.thresholds_window = 15;
  EXPECT_FALSE(hv::thresholds_window_mismatch(s, 15));
  const auto w = hv::thresholds_window_mismatch(s, 1);
  ASSERT_TRUE(w);
  EXPECT_NE(w->find("hoi.window = 1"), std::string::npos) << *w;
  EXPECT_NE(w->find("thresholds_window = 15"), std::string::npos) << *w;
  EXPECT_NE(w->find("--calib-window 1"), std::string::npos) << *w;
  s.thresholds_window_alpha = 0.1;  // calibrated on an exponential window (thresholds_window unused)
  EXPECT_FALSE(hv::thresholds_window_mismatch(s, hv::GraspWindow::exponential(0.1)));
  const auto e = hv::thresholds_window_mismatch(s, 15);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("hoi.window = 15 but"), std::string::npos) << *e;
  EXPECT_NE(e->find("thresholds_window_alpha = 0.1"), std::string::npos) << *e;
  EXPECT_NE(e->find("set hoi.window_alpha = 0.1"), std::string::npos) << *e;
  const auto f = hv::thresholds_window_mismatch(s, hv::GraspWindow::exponential(0.2));
  ASSERT_TRUE(f);
  EXPECT_NE(f->find("hoi.window_alpha = 0.2 but"), std::string::npos) << *f;
  EXPECT_NE(f->find("--calib-window e0.2"), std::string::npos) << *f;
  s.thresholds.clear();  // no thresholds: nothing to mismatch
  EXPECT_FALSE(hv::thresholds_window_mismatch(s, 1));
}

#ifdef HRC_HOI_BIN
#include "run_hoi.hpp"

using hrc::vision::test::run_hoi;

TEST(HoiTrainCliTest, CalibWindowErrorsNameTheOption) {
  // checked before the data are loaded: the (missing) data directory is never reached
  const std::string base = "train --data /nonexistent --classes a,b --out /nonexistent/m ";
  hrc::vision::test::expect_cli_errors(base, {
      {"--calib-window 0", "--calib-window '0': expected a window length 1..100"},
      {"--calib-window e0", "--calib-window 'e0'"},
      {"--calib-window e1.5", "0 < alpha <= 1"},
      {"--calib-window e0.1 --calib-split random", "use tail with --calib-window > 1 or e<alpha>"},
      {"--calib-window 101", "1..100"},
      {"--calib-window 5x", "--calib-window '5x'"},
      {"--calib-window 15 --holdout 0.2", "not with --holdout"},
      {"--calib-split tail --holdout 0.2", "not with --holdout"},
      {"--calib-window 15 --calib-split random", "use tail with --calib-window > 1"},
      {"--calib-split last", "--calib-split 'last': expected random or tail"},
  });
}

TEST(HoiTrainCliTest, HelpDescribesCalibWindow) {
  const auto [code, out] = run_hoi("--help");
  EXPECT_EQ(code, 0);
  for (const char* s : {"--calib-window N", "thresholds_window", "last --calib", "--calib-split random|tail"}) EXPECT_NE(out.find(s), std::string::npos) << s;
}
#endif
