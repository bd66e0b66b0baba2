#include <gtest/gtest.h>

#include <vector>

#include "hrc/log/logger.hpp"

namespace {

struct Captured {
  hrc::log::Level level;
  std::string logger, message;
};

class LoggerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hrc::log::set_sink([this](const hrc::log::Record& r) {
      records_.push_back({r.level, std::string(r.logger), std::string(r.message)});
    });
    hrc::log::set_level(hrc::log::Level::Info);
  }
  void TearDown() override { hrc::log::set_sink(hrc::log::text_sink()); }
  std::vector<Captured> records_;
};

TEST_F(LoggerTest, FormatsAndFiltersByLevel) {
  hrc::log::Logger log("mocap");
  HRC_LOG_INFO(log, "dropped {} samples on {}", 3, "rt/hrc/mocap");
  HRC_LOG_DEBUG(log, "hidden {}", 1);
  ASSERT_EQ(records_.size(), 1u);
  EXPECT_EQ(records_[0].logger, "mocap");
  EXPECT_EQ(records_[0].message, "dropped 3 samples on rt/hrc/mocap");
  hrc::log::set_level(hrc::log::Level::Debug);
  HRC_LOG_DEBUG(log, "shown {}", 2);
  EXPECT_EQ(records_.size(), 2u);
}

TEST_F(LoggerTest, LevelNames) {
  EXPECT_STREQ(hrc::log::to_string(hrc::log::Level::Warn), "WARN");
  EXPECT_STREQ(hrc::log::to_string(hrc::log::Level::Error), "ERROR");
}

}  // namespace
