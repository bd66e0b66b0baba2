// Generated JSON conversions (X_json.hpp): every type in every SampleShape survives
// to_json_value -> dump -> parse -> from_json_value bit-exactly, extreme doubles included, and errors name
// the field path and what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "hrc/comm/type_support.hpp"
#include "hrc_idl/all_json.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"

using hrc::comm::to_cdr;
using hrc::comm::TypeSupport;
using hrc::idl::testing::make_sample;
using hrc::idl::testing::SampleShape;
using nlohmann::json;

namespace {

constexpr SampleShape kShapes[] = {SampleShape::Empty, SampleShape::Typical, SampleShape::MaxBound};

/// Through text, as the tools use it.
template <class T>
T through_text(const T& sample) {
  const std::string text = to_json_value(sample).dump();
  T back{};
  const auto err = from_json_value(json::parse(text), back);
  EXPECT_EQ(err, std::nullopt) << text.substr(0, 200);
  return back;
}

template <class T>
void check_round_trip() {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  for (SampleShape shape : kShapes) {
    SCOPED_TRACE(static_cast<int>(shape));
    const T sample = make_sample<T>(shape);
    const T back = through_text(sample);
    EXPECT_EQ(back, sample);
    // Bit-exact (== treats -0.0 and 0.0 alike): compare the CDR bytes.
    EXPECT_EQ(to_cdr(back), to_cdr(sample));
  }
}

#define HRC_JSON_ROUND_TRIP(T) check_round_trip<T>();

TEST(JsonRoundTrip, EveryTypeEveryShape) { HRC_IDL_FOR_EACH_TYPE(HRC_JSON_ROUND_TRIP) }

std::uint64_t bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

TEST(JsonRoundTrip, ExtremeDoublesAreExact) {
  using L = std::numeric_limits<double>;
  for (double d : {L::denorm_min(), L::max(), L::lowest(), -0.0, L::min(), L::epsilon(), 0.1, -1e-300}) {
    hrc_common::msg::Vector3 v;
    v.x = d;
    v.y = -d;
    const auto back = through_text(v);
    EXPECT_EQ(bits(back.x), bits(v.x)) << d;
    EXPECT_EQ(bits(back.y), bits(v.y)) << d;
  }
}

TEST(JsonRoundTrip, NonFiniteAsStrings) {
  hrc_common::msg::Vector3 v;
  v.x = std::numeric_limits<double>::infinity();
  v.y = -std::numeric_limits<double>::infinity();
  v.z = std::numeric_limits<double>::quiet_NaN();
  const json j = to_json_value(v);
  EXPECT_EQ(j["x"], "inf");
  EXPECT_EQ(j["y"], "-inf");
  EXPECT_EQ(j["z"], "nan");
  const auto back = through_text(v);
  EXPECT_TRUE(std::isinf(back.x) && back.x > 0);
  EXPECT_TRUE(std::isinf(back.y) && back.y < 0);
  EXPECT_TRUE(std::isnan(back.z));
}

TEST(JsonShape, EnumsAsNamesKeysAsMembers) {
  auto hb = make_sample<hrc_system::msg::Heartbeat>(SampleShape::Typical);
  hb.state = hrc_system::msg::ServiceState::SERVICE_ACTIVE;
  const json j = to_json_value(hb);
  EXPECT_EQ(j["state"], "SERVICE_ACTIVE");
  EXPECT_TRUE(j["service_id"].is_array());
  EXPECT_EQ(j["service_id"].size(), 16u);
  EXPECT_TRUE(j["header"]["stamp"].contains("nanosec"));
}

template <class T>
std::string error_of(const std::string& text) {
  T v{};
  auto err = from_json_value(json::parse(text), v);
  return err.value_or("<no error>");
}

TEST(JsonErrors, NameThePathAndTheExpectation) {
  using hrc_robot::msg::JointState;
  using hrc_system::msg::Heartbeat;
  EXPECT_EQ(error_of<JointState>(R"({"header":{"stamp":{"sec":"x"}}})"),
            "header.stamp.sec: expected int32 (-2147483648..2147483647), got string \"x\"");
  EXPECT_EQ(error_of<JointState>(R"({"robot_id":2147483648})"),
            "robot_id: expected int32 (-2147483648..2147483647), got number 2147483648");
  EXPECT_EQ(error_of<JointState>(R"({"position":[1.0,"a"]})"),
            "position[1]: expected double (a number, \"nan\", \"inf\" or \"-inf\"), got string \"a\"");
  EXPECT_EQ(error_of<JointState>(R"([1])"), "(top level): expected object (hrc_robot::msg::JointState), got array");
  const std::string unknown = error_of<JointState>(R"({"robot":1})");
  EXPECT_NE(unknown.find("robot: unknown field of hrc_robot::msg::JointState (fields: "), std::string::npos) << unknown;
  EXPECT_NE(error_of<Heartbeat>(R"({"state":"ACTIVE"})").find("state: expected one of hrc_system::msg::ServiceState {"),
            std::string::npos);
  EXPECT_EQ(error_of<Heartbeat>(R"({"service_id":[1,2]})"), "service_id: expected array of 16 elements, got 2");
  EXPECT_EQ(error_of<Heartbeat>(R"({"service_id":[256,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]})"),
            "service_id[0]: expected octet (0..255), got number 256");
  EXPECT_EQ(error_of<Heartbeat>(R"({"seq":-1})"), "seq: expected uint64 (0..18446744073709551615), got number -1");
  EXPECT_EQ(error_of<Heartbeat>(R"({"uptime_s":1.5})"), "uptime_s: expected uint32 (0..4294967295), got number 1.5");
  EXPECT_EQ(error_of<Heartbeat>(R"({"name":")" + std::string(65, 'a') + R"("})"),
            "name: length 65 exceeds bound 64");
}

TEST(JsonParse, MissingFieldsKeepDefaults) {
  hrc_robot::msg::JointState js;
  ASSERT_EQ(from_json_value(json::parse(R"({"robot_id":7,"position":[0.5,-0.25]})"), js), std::nullopt);
  EXPECT_EQ(js.robot_id, 7);
  EXPECT_EQ(js.position, (std::vector<double>{0.5, -0.25}));
  EXPECT_TRUE(js.name.empty());
}

TEST(JsonParse, FloatOutOfRangeIsAnError) {
  hrc_perception::msg::Landmark lm;
  EXPECT_EQ(from_json_value(json::parse(R"({"x":1e300})"), lm), "x: 1e+300 is out of the range of float");
  ASSERT_EQ(from_json_value(json::parse(R"({"x":3.4028234663852886e+38,"y":"-inf"})"), lm), std::nullopt);
  EXPECT_EQ(lm.x, std::numeric_limits<float>::max());
  EXPECT_EQ(lm.y, -std::numeric_limits<float>::infinity());
}

}  // namespace
