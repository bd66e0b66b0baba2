#include <gtest/gtest.h>

#include "contact/dataset.hpp"

namespace ft = hrc::force_torque;

TEST(ContactDatasetTest, LoadsUpstreamCsv) {
  const auto w = ft::load_windows_csv(HRC_SHARED_DATA_DIR "/contact-primitives/Ru.csv");
  ASSERT_EQ(w.size(), 261u);  // 66 PULL + 66 PUSH + 62 SHAKE + 67 TWIST
  EXPECT_EQ(w[0].user, "Ru");
  for (const auto& x : w) {
    ASSERT_EQ(x.steps, 50u);
    ASSERT_EQ(x.data.size(), 50u * ft::kChannels);
  }
  std::size_t per[4] = {0, 0, 0, 0};
  for (const auto& x : w) ++per[x.label];
  EXPECT_EQ(per[0], 66u);
  EXPECT_EQ(per[2], 62u);
}

TEST(ContactDatasetTest, FirstRowValues) {
  const auto w = ft::load_windows_csv(HRC_SHARED_DATA_DIR "/contact-primitives/Mar.csv");
  EXPECT_EQ(w[0].label, 0u);                       // PULL
  EXPECT_FLOAT_EQ(w[0].data[0], 0.0f);             // t
  EXPECT_FLOAT_EQ(w[0].data[1], 0.732558f);        // j0
  EXPECT_FLOAT_EQ(w[0].data[9], 10.8506f);         // fz
  EXPECT_FLOAT_EQ(w[0].data[ft::kChannels + 0], 0.0100756f);  // t of step 1
}

TEST(ContactDatasetTest, MissingFileIsNamed) {
  try {
    (void)ft::load_windows_csv("/nonexistent/contact.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/contact.csv"), std::string::npos);
  }
}

TEST(ContactDatasetTest, ResampleInterpolatesLinearly) {
  ft::Recording r;
  r.t = {0.0, 1.0};
  ft::SensorSample a{}, b{};
  b[6] = 10.f;
  r.samples = {a, b};
  const auto u = ft::resample(r, 10.0);
  ASSERT_GE(u.t.size(), 10u);
  EXPECT_NEAR(u.samples[5][6], 5.0f, 1e-4);
}

TEST(ContactDatasetTest, ContinuousRecording) {
  const auto r = ft::load_recording_json(HRC_SHARED_DATA_DIR
                                         "/contact-primitives/continuous/paper_analysis/first_attempt/5pull1.json");
  EXPECT_EQ(r.t.size(), 254u);
  EXPECT_NEAR(r.samples[0][0], -3.7706, 1e-3);  // j0
}
