#include <gtest/gtest.h>

#include "hrc/config/reader.hpp"

namespace {

using hrc::config::Reader;

struct Cfg {
  double rate_hz{90.0};
  int window{20};
  bool enabled{true};
  std::string vendor{"cyclonedds"};
  std::string name{"mocap"};
};

hrc::Status read_all(Reader& r, Cfg& c) {
  r.read("sensor.rate_hz", c.rate_hz, 1.0, 1000.0);
  r.read("sensor.window", c.window, 1, 600);
  r.read("sensor.enabled", c.enabled);
  r.read_choice("dds.vendor", c.vendor, {"fastdds", "cyclonedds"});
  r.read("name", c.name);
  return r.finish();
}

TEST(ConfigReader, DefaultsWhenAbsent) {
  auto r = Reader::from_string("", "test.yaml").value();
  Cfg c;
  ASSERT_TRUE(read_all(r, c));
  EXPECT_EQ(c.rate_hz, 90.0);
  EXPECT_EQ(c.vendor, "cyclonedds");
}

TEST(ConfigReader, ValuesAndOverrides) {
  auto r = Reader::from_string("sensor: {rate_hz: 30, window: 5}\nname: cam\n", "test.yaml",
                               {"sensor.window=7", "dds.vendor=fastdds"}).value();
  Cfg c;
  ASSERT_TRUE(read_all(r, c));
  EXPECT_EQ(c.rate_hz, 30.0);
  EXPECT_EQ(c.window, 7);
  EXPECT_EQ(c.vendor, "fastdds");
  EXPECT_EQ(c.name, "cam");
}

TEST(ConfigReader, OutOfRangeNamesFileFieldAndRange) {
  auto r = Reader::from_string("sensor: {rate_hz: 5000}\n", "mocap.yaml").value();
  Cfg c;
  auto st = read_all(r, c);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("mocap.yaml: sensor.rate_hz is 5000, allowed range 1..1000"), std::string::npos)
      << st.error().message;
  EXPECT_EQ(c.rate_hz, 90.0);  // the default is kept, never a half-applied value
}

TEST(ConfigReader, NotANumberAndBadChoiceAndBadBool) {
  auto r = Reader::from_string("sensor: {window: ten, enabled: maybe}\ndds: {vendor: opendds}\n", "x.yaml").value();
  Cfg c;
  auto st = read_all(r, c);
  ASSERT_FALSE(st);
  const auto& m = st.error().message;
  EXPECT_NE(m.find("sensor.window 'ten' is not a number in 1..600"), std::string::npos) << m;
  EXPECT_NE(m.find("sensor.enabled 'maybe' is not a boolean"), std::string::npos) << m;
  EXPECT_NE(m.find("dds.vendor is 'opendds', allowed: fastdds, cyclonedds"), std::string::npos) << m;
}

TEST(ConfigReader, UnknownKeysAreErrors) {
  auto r = Reader::from_string("sensor: {rate_hz: 30, widnow: 5}\n", "typo.yaml").value();
  Cfg c;
  auto st = read_all(r, c);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("typo.yaml: sensor.widnow is not a known setting"), std::string::npos)
      << st.error().message;
}

TEST(ConfigReader, SyntaxErrorHasLine) {
  auto r = Reader::from_string("a: 1\nb: [1, 2\n", "broken.yaml");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("broken.yaml:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("YAML syntax error"), std::string::npos);
}

TEST(ConfigReader, MalformedOverride) {
  auto r = Reader::from_string("", "x.yaml", {"no_equals_sign"});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("key.path=value"), std::string::npos);
}

TEST(ConfigReader, MissingFile) {
  auto r = Reader::load("/nonexistent/cfg.yaml", {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("/nonexistent/cfg.yaml: cannot be read"), std::string::npos);
}

}  // namespace
