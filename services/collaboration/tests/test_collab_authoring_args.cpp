// The arguments of authoring commands: what each parses to (hand-computed on a small clip whose
// clock starts at 2 s) and the errors that name the argument and its allowed values.
#include <gtest/gtest.h>

#include "core/authoring_args.hpp"
#include "core/performance_locator.hpp"

namespace hc = hrc::collaboration;
using hc::AuthoringArgs;
using hc::ErrorCode;

namespace {

/// 11 frames at 10 Hz, t = 2.0, 2.1, ..., 3.0 s.
hc::MotionClip clip_from_2s() {
  hc::MotionClip clip;
  clip.rate_hz = 10.0;
  for (int k = 0; k <= 10; ++k) clip.frames.push_back({2.0 + 0.1 * k, hc::Vec9::Constant(k)});
  return clip;
}

/// The error of a failed parse, as "code: message".
template <class T>
std::string failure(const hc::Result<T>& r) {
  return r ? std::string("(no error)") : std::string(hc::to_string(r.error().code)) + ": " + r.error().message;
}

TEST(AuthoringArgsTest, NumbersAndIndicesMustBeWholeAndFinite) {
  EXPECT_DOUBLE_EQ(hc::arg_number({{"t", "-1.5"}}, "t").value(), -1.5);
  EXPECT_EQ(hc::arg_index({{"begin", "7"}}, "begin").value(), 7u);
  EXPECT_EQ(failure(hc::arg_number({}, "t")), "invalid_argument: missing argument 't'");
  for (const char* bad : {"", "abc", "1.5x", "nan", "inf"})
    EXPECT_EQ(failure(hc::arg_number({{"t", bad}}, "t")), std::string("invalid_argument: argument 't' is not a number: '") + bad + "'");
  for (const char* bad : {"-1", "2.5", "2e9"})
    EXPECT_EQ(failure(hc::arg_index({{"begin", bad}}, "begin")), "invalid_argument: argument 'begin' must be a non-negative integer")
        << bad;
}

using Range = std::pair<std::size_t, std::size_t>;

TEST(AuthoringArgsTest, AFrameRangeIsIndicesOrSecondsOnTheClipsClock) {
  const auto clip = clip_from_2s();
  EXPECT_EQ(hc::parse_frame_range(clip, {{"begin", "2"}, {"end", "5"}}).value(), Range(2, 5));
  // Seconds: the frames nearest to 2.2 s and 2.5 s, end inclusive -> [2, 6).
  EXPECT_EQ(hc::parse_frame_range(clip, {{"start_s", "2.2"}, {"end_s", "2.5"}}).value(),
            Range(2, 6));
  EXPECT_EQ(hc::parse_frame_range(clip, {{"start_s", "2.0"}, {"end_s", "3.0"}}).value(),
            Range(0, 11));
  EXPECT_EQ(failure(hc::parse_frame_range(clip, {{"begin", "2"}})), "invalid_argument: missing argument 'end'");
  EXPECT_EQ(failure(hc::parse_frame_range(clip, {{"start_s", "2.2"}})), "invalid_argument: missing argument 'end_s'");
  const std::string outside = "out_of_range: time range [1.900000, 2.500000] s is not inside the clip [2.000000, 3.000000] s";
  EXPECT_EQ(failure(hc::parse_frame_range(clip, {{"start_s", "1.9"}, {"end_s", "2.5"}})), outside);
  EXPECT_EQ(failure(hc::parse_frame_range(clip, {{"start_s", "2.5"}, {"end_s", "2.5"}})),
            "out_of_range: time range [2.500000, 2.500000] s is not inside the clip [2.000000, 3.000000] s");
  EXPECT_EQ(failure(hc::parse_frame_range(hc::MotionClip{}, {{"start_s", "0"}, {"end_s", "1"}})), "empty_clip: the clip is empty");
}

TEST(AuthoringArgsTest, AGroupIsATriggerByDefaultNamedByItsFirstFrame) {
  const auto clip = clip_from_2s();
  auto g = hc::parse_group(clip, {{"begin", "3"}, {"end", "8"}}).value();
  EXPECT_EQ(g.name, "group_3");
  EXPECT_EQ(g.type, hc::GroupType::Trigger);
  EXPECT_EQ(g.begin, 3u);
  EXPECT_EQ(g.end, 8u);
  g = hc::parse_group(clip, {{"type", "synchronize"}, {"name", "carry"}, {"start_s", "2.1"}, {"end_s", "2.4"}}).value();
  EXPECT_EQ(g.name, "carry");
  EXPECT_EQ(g.type, hc::GroupType::Synchronize);
  EXPECT_EQ(g.begin, 1u);
  EXPECT_EQ(g.end, 5u);
  for (const char* bad : {"empty", "wave"})
    EXPECT_EQ(failure(hc::parse_group(clip, {{"type", bad}, {"begin", "0"}, {"end", "2"}})),
              std::string("invalid_argument: argument 'type' must be trigger or synchronize, not '") + bad + "'");
}

TEST(AuthoringArgsTest, RobotsAreNamedByTheCommandOrTheConfiguration) {
  EXPECT_EQ(hc::parse_robots({}, {"arm"}).value(), std::vector<std::string>{"arm"});
  EXPECT_EQ(hc::parse_robots({{"robots", "left,,right"}}, {"arm"}).value(), (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(failure(hc::parse_robots({{"robots", ","}}, {"arm"})), "invalid_argument: argument 'robots' names no robot");
  EXPECT_EQ(failure(hc::parse_robots({}, {})), "invalid_argument: argument 'robots' names no robot");

  hc::AuthoredTask task;
  task.robots = {hc::TaskSequence("left"), hc::TaskSequence("right")};
  EXPECT_EQ(hc::parse_robot_index(task, {}).value(), 0u);
  EXPECT_EQ(hc::parse_robot_index(task, {{"robot", "right"}}).value(), 1u);
  EXPECT_EQ(failure(hc::parse_robot_index(task, {{"robot", "arm"}})), "not_found: no robot named 'arm'");
}

TEST(AuthoringArgsTest, AnActionLastsAsLongAsItsSynchronizeGroupOrAsLongAsAsked) {
  const hc::Group sync{"carry", hc::GroupType::Synchronize, 2, 8}, trigger{"wave", hc::GroupType::Trigger, 0, 4};
  EXPECT_DOUBLE_EQ(hc::parse_action_duration(sync, 10.0, {}).value(), 0.5);  // frames 2..7 span 5 intervals of 0.1 s
  EXPECT_DOUBLE_EQ(hc::parse_action_duration(trigger, 10.0, {}).value(), 1.0);
  EXPECT_DOUBLE_EQ(hc::parse_action_duration(trigger, 10.0, {{"duration_s", "2.5"}}).value(), 2.5);
  for (const char* bad : {"0", "-1", "3601"})
    EXPECT_EQ(failure(hc::parse_action_duration(trigger, 10.0, {{"duration_s", bad}})),
              std::string("invalid_argument: argument 'duration_s' is ") + bad + ", allowed range (0, 3600] s");
  EXPECT_EQ(failure(hc::parse_action_duration(trigger, 10.0, {{"duration_s", "soon"}})),
            "invalid_argument: argument 'duration_s' is not a number: 'soon'");
}

TEST(AuthoringArgsTest, TeachMissedLooksBackTwoSecondsOrAsLongAsAskedUpToThirty) {
  EXPECT_DOUBLE_EQ(hc::parse_teach_window({}).value(), hc::kTeachSearchSeconds);
  EXPECT_DOUBLE_EQ(hc::parse_teach_window({{"within", "8"}}).value(), 8.0);
  EXPECT_DOUBLE_EQ(hc::parse_teach_window({{"within", "30"}}).value(), 30.0);
  for (const std::string bad : {"0", "-2", "30.5"})
    EXPECT_EQ(failure(hc::parse_teach_window({{"within", bad}})),
              "invalid_argument: argument 'within' is " + bad + ", allowed range (0, 30] s");
  EXPECT_EQ(failure(hc::parse_teach_window({{"within", "nan"}})), "invalid_argument: argument 'within' is not a number: 'nan'");
}

TEST(AuthoringArgsTest, WaypointsAreEvenlySpacedJointVectorsOfOneDimension) {
  auto rc = hc::parse_robot_clip({{"waypoints", "0,0;1,2;2,4.5"}, {"command", "pick_red"}}, 2.0).value();
  EXPECT_EQ(rc.command, "pick_red");
  ASSERT_EQ(rc.t, (std::vector<double>{0.0, 1.0, 2.0}));
  ASSERT_EQ(rc.q.size(), 3u);
  EXPECT_EQ(rc.q[1], Eigen::Vector2d(1, 2));
  EXPECT_EQ(rc.q[2], Eigen::Vector2d(2, 4.5));
  EXPECT_EQ(failure(hc::parse_robot_clip({}, 1.0)), "invalid_argument: missing argument 'waypoints' (\"q,q,..;q,q,..\")");
  EXPECT_EQ(failure(hc::parse_robot_clip({{"waypoints", "0,0"}}, 1.0)),
            "invalid_argument: argument 'waypoints' needs at least 2 waypoints");
  EXPECT_EQ(failure(hc::parse_robot_clip({{"waypoints", "0,0;1,2,3"}}, 1.0)),
            "invalid_argument: argument 'waypoints' has 3 joints in waypoint 1 but 2 in waypoint 0");
  EXPECT_EQ(failure(hc::parse_robot_clip({{"waypoints", "0,0;1,x"}}, 1.0)),
            "invalid_argument: argument 'waypoints' has a bad number 'x' in waypoint 1");
  EXPECT_EQ(failure(hc::parse_robot_clip({{"waypoints", "0,nan;1,1"}}, 1.0)),
            "invalid_argument: argument 'waypoints' has a bad number 'nan' in waypoint 0");
}

}  // namespace
