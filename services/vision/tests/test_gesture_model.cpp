#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "gesture/gesture_synth.hpp"
#include "hrc/ml/metrics.hpp"

namespace fs = std::filesystem;
namespace hv = hrc::vision;

TEST(GestureSynthTest, SequencesAreLabelledAndNormalised) {
  hv::GestureSynth s(3);
  const auto p = s.random_person();
  const auto seq = s.sequence(p, 5, 10, 12, 4, 0.3);
  ASSERT_EQ(seq.frames.size(), seq.label.size());
  ASSERT_EQ(seq.frames.size(), seq.transition.size());
  EXPECT_GE(seq.frames.size(), 5u * (10 + 4));
  for (const auto& f : seq.frames) {
    for (const auto& pt : f) {
      for (float v : pt) {
        EXPECT_GE(v, -1e-6f);
        EXPECT_LE(v, 1.0f + 1e-6f);
      }
    }
  }
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    if (seq.transition[i]) {
      EXPECT_EQ(seq.label[i], 4u);
    }
  }
}

TEST(GestureSynthTest, SameSeedSameData) {
  hv::GestureSynth a(9), b(9);
  const auto x = a.frames({hv::Gesture::L}, 3, 2);
  const auto y = b.frames({hv::Gesture::L}, 3, 2);
  EXPECT_EQ(x.frames[2][8][0], y.frames[2][8][0]);
}

TEST(GestureModelTest, TinyTrainingSeparatesGestures) {
  hv::set_torch_threads(1);
  const std::vector<hv::Gesture> four{hv::Gesture::A, hv::Gesture::F, hv::Gesture::L, hv::Gesture::Y};
  hv::GestureSynth s(1);
  const auto train = s.frames(four, 150, 4);
  hv::LandmarkNetSpec spec;
  spec.format = "hrc-gesture-model";
  spec.classes = {"A", "F", "L", "Y"};
  hv::LandmarkTrainConfig cfg;
  cfg.epochs = 6;
  cfg.threads = 1;
  cfg.rotate_deg = 0;
  const auto net = hv::LandmarkNet::train(spec, train.frames, train.label, cfg);
  hv::GestureSynth t(77);  // unseen people
  const auto test = t.frames(four, 50, 3);
  hrc::ml::ConfusionMatrix cm(spec.classes);
  const auto logits = net.logits(test.frames);
  for (std::size_t i = 0; i < logits.size(); ++i) cm.add_probs(test.label[i], hv::softmax(logits[i]));
  EXPECT_GT(cm.report().accuracy, 0.6);  // chance 0.25
  const fs::path dir = fs::temp_directory_path() / ("test_gesture_model_" + std::to_string(::getpid()));
  net.save(dir);
  EXPECT_THROW((void)hv::LandmarkNet::load(dir, "hrc-hoi-model"), hv::ModelError);
  EXPECT_NO_THROW((void)hv::LandmarkNet::load(dir, "hrc-gesture-model"));
  fs::remove_all(dir);
}
