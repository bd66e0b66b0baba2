#include <gtest/gtest.h>

#include <filesystem>

#include "hrc/ml/plot.hpp"
#include "hrc/ml/report.hpp"

namespace fs = std::filesystem;

TEST(ReportTest, JsonRoundTrip) {
  hrc::ml::ConfusionMatrix cm{{"PULL", "PUSH"}};
  cm.add(0, 0, 0.9); cm.add(1, 0, 0.6, 0.4); cm.add(1, 1, 0.8);
  const auto j = hrc::ml::to_json(cm.report());
  const fs::path file = fs::temp_directory_path() / "test_ml_report.json";
  hrc::ml::write_json(file, j);
  const auto back = hrc::ml::read_json(file);
  EXPECT_EQ(back["classes"][1], "PUSH");
  EXPECT_EQ(back["confusion"][1][0], 1);
  EXPECT_NEAR(back["accuracy"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(back["per_class"][0]["confidence"]["fp"]["mean"].get<double>(), 0.6, 1e-12);
  EXPECT_FALSE(hrc::ml::to_text(cm.report()).empty());
  // PNG: written when matplotlib exists, otherwise a warning message and no failure.
  const fs::path png = fs::temp_directory_path() / "test_ml_report.png";
  fs::remove(png);
  const auto out = hrc::ml::plot_confusion_matrix(file, png);
  EXPECT_EQ(out.written, fs::exists(png)) << out.message;
  if (!out.written) {
    EXPECT_FALSE(out.message.empty());
  }
  fs::remove(file);
  fs::remove(png);
}

TEST(ReportTest, MissingFileNamesIt) {
  try {
    (void)hrc::ml::read_json("/nonexistent/x.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.json"), std::string::npos);
  }
}
