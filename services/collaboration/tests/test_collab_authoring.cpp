// Authoring FSM: transition table (TEST_P over every mode x operation) and operation errors.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "core/authoring_fsm.hpp"

namespace hc = hrc::collaboration;
using hc::Mode;
using hc::Op;

namespace {

constexpr Mode kModes[] = {Mode::HumanAuthoring, Mode::RobotAuthoring, Mode::Observation, Mode::Preview, Mode::Action};
constexpr Op kOps[] = {Op::Record, Op::FinishRecording, Op::Extend, Op::Group, Op::Ungroup, Op::Trim, Op::SelectGroup,
                       Op::AssignRobotAction, Op::CancelRobotAuthoring, Op::Preview, Op::StopPreview, Op::Act, Op::StopAction,
                       Op::RecordExample, Op::ClearExamples, Op::TeachMissed};

/// Expected workflow, written independently of the implementation's table.
std::optional<Mode> expected(Mode m, Op op) {
  switch (m) {
    case Mode::HumanAuthoring:
      if (op == Op::Record) return Mode::HumanAuthoring;
      if (op == Op::FinishRecording) return Mode::Observation;
      return std::nullopt;
    case Mode::Observation:
      if (op == Op::Group || op == Op::Ungroup || op == Op::Trim || op == Op::ClearExamples) return Mode::Observation;
      if (op == Op::Extend || op == Op::RecordExample) return Mode::HumanAuthoring;
      if (op == Op::SelectGroup) return Mode::RobotAuthoring;
      if (op == Op::Preview) return Mode::Preview;
      if (op == Op::Act) return Mode::Action;
      return std::nullopt;
    case Mode::RobotAuthoring:
      if (op == Op::AssignRobotAction || op == Op::CancelRobotAuthoring) return Mode::Observation;
      return std::nullopt;
    case Mode::Preview:
      return op == Op::StopPreview ? std::optional<Mode>(Mode::Observation) : std::nullopt;
    case Mode::Action:
      if (op == Op::TeachMissed || op == Op::ClearExamples) return Mode::Action;
      return op == Op::StopAction ? std::optional<Mode>(Mode::Observation) : std::nullopt;
  }
  return std::nullopt;
}

class TransitionTableTest : public testing::TestWithParam<std::tuple<Mode, Op>> {};

}  // namespace

TEST_P(TransitionTableTest, MatchesWorkflow) {
  const auto [m, op] = GetParam();
  EXPECT_EQ(hc::next_mode(m, op), expected(m, op)) << hc::to_string(m) << " x " << hc::to_string(op);
}

INSTANTIATE_TEST_SUITE_P(AllModesAllOps, TransitionTableTest,
                         testing::Combine(testing::ValuesIn(kModes), testing::ValuesIn(kOps)),
                         [](const auto& p) {
                           return std::string(hc::to_string(std::get<0>(p.param))) + "_" +
                                  hc::to_string(std::get<1>(p.param));
                         });

TEST(TransitionTableTest, TableHasNoDuplicateRows) {
  std::set<std::pair<int, int>> seen;
  for (const auto& t : hc::transitions())
    EXPECT_TRUE(seen.insert({static_cast<int>(t.from), static_cast<int>(t.op)}).second);
}

namespace {

struct SessionTest : testing::Test {
  hc::AuthoringSession s{"demo", {"arm", "cam"}};
  void record_line(double seconds) {
    for (int k = 0; k <= static_cast<int>(seconds * 90); ++k) {
      hc::MotionFrame f;
      f.t = k / 90.0;
      f.v(6) = 0.5 * std::sin(k / 10.0);
      f.v(8) = 0.01 * k;
      ASSERT_TRUE(s.record(f));
    }
  }
  hc::RobotClip robot_clip(double duration) {
    hc::RobotClip c;
    c.command = "move";
    for (int k = 0; k <= 10; ++k) {
      c.t.push_back(duration * k / 10.0);
      c.q.push_back(Eigen::VectorXd::Constant(6, k));
    }
    return c;
  }
};

}  // namespace

TEST_F(SessionTest, RejectsOperationsNotAllowedInMode) {
  EXPECT_EQ(s.mode(), Mode::HumanAuthoring);
  auto st = s.group("arm", {"g", hc::GroupType::Trigger, 0, 10});
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, hc::ErrorCode::NotAllowed);
  EXPECT_NE(st.error().message.find("Group"), std::string::npos);
  EXPECT_NE(st.error().message.find("HumanAuthoring"), std::string::npos);
  EXPECT_EQ(s.act().error().code, hc::ErrorCode::NotAllowed);
  EXPECT_EQ(s.push({}).error().code, hc::ErrorCode::NotAllowed);
}

TEST_F(SessionTest, EmptyRecordingIsAnError) {
  EXPECT_EQ(s.finish_recording().error().code, hc::ErrorCode::EmptyClip);
  EXPECT_EQ(s.mode(), Mode::HumanAuthoring);
}

TEST_F(SessionTest, GroupErrorsOverlapOutOfRangeAndUnknownRobot) {
  record_line(3.0);
  ASSERT_TRUE(s.finish_recording());
  EXPECT_EQ(s.mode(), Mode::Observation);
  const auto n = s.task().clip.size();
  EXPECT_EQ(n, 271u);
  ASSERT_TRUE(s.group("arm", {"wave", hc::GroupType::Trigger, 10, 100}));
  EXPECT_EQ(s.group("arm", {"x", hc::GroupType::Synchronize, 50, 150}).error().code, hc::ErrorCode::Overlap);
  EXPECT_EQ(s.group("arm", {"x", hc::GroupType::Synchronize, 200, n + 1}).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.group("arm", {"x", hc::GroupType::Synchronize, 120, 120}).error().code, hc::ErrorCode::InvalidArgument);
  EXPECT_EQ(s.group("nobody", {"x", hc::GroupType::Trigger, 120, 130}).error().code, hc::ErrorCode::NotFound);
  // Another robot has its own sequence over the same clip: overlapping the arm's group is fine.
  EXPECT_TRUE(s.group("cam", {"follow", hc::GroupType::Synchronize, 0, 200}));
  EXPECT_EQ(s.ungroup("arm", 5).error().code, hc::ErrorCode::NotFound);
  EXPECT_TRUE(s.ungroup("arm", 50));
  EXPECT_TRUE(s.task().robots[0].groups().empty());
}

TEST_F(SessionTest, EmptyGroupsFillUngroupedStretches) {
  record_line(2.0);
  ASSERT_TRUE(s.finish_recording());
  ASSERT_TRUE(s.group("arm", {"a", hc::GroupType::Trigger, 20, 60}));
  ASSERT_TRUE(s.group("arm", {"b", hc::GroupType::Synchronize, 60, 120}));
  const auto full = s.task().robots[0].full_sequence(s.task().clip.size());
  ASSERT_EQ(full.size(), 4u);
  EXPECT_EQ(full[0].type, hc::GroupType::Empty);
  EXPECT_EQ(full[0].end, 20u);
  EXPECT_EQ(full[3].type, hc::GroupType::Empty);
  EXPECT_EQ(full[3].begin, 120u);
  EXPECT_EQ(full[3].end, s.task().clip.size());
}

TEST_F(SessionTest, FullWorkflowRecordGroupAuthorPreviewAct) {
  record_line(3.0);
  ASSERT_TRUE(s.finish_recording());
  ASSERT_TRUE(s.extend());
  EXPECT_EQ(s.mode(), Mode::HumanAuthoring);
  for (int k = 0; k < 45; ++k) {
    hc::MotionFrame f;
    f.t = 100.0 + k / 90.0;  // any clock: the extension is re-timed after the clip
    f.v(8) = 5.0;            // offset removed by the cross-fade from the last pose
    ASSERT_TRUE(s.record(f));
  }
  ASSERT_TRUE(s.finish_recording());
  const auto& clip = s.task().clip;
  EXPECT_EQ(clip.size(), 271u + 45u);
  EXPECT_NEAR(clip.frames[271].v(8), clip.frames[270].v(8), 0.2);
  ASSERT_TRUE(s.trim(0, 300));
  EXPECT_EQ(s.task().clip.size(), 300u);
  EXPECT_EQ(s.trim(10, 400).error().code, hc::ErrorCode::OutOfRange);

  ASSERT_TRUE(s.group("arm", {"sync", hc::GroupType::Synchronize, 0, 91}));
  EXPECT_EQ(s.select_group("arm", 3).error().code, hc::ErrorCode::OutOfRange);
  ASSERT_TRUE(s.select_group("arm", 0));
  EXPECT_EQ(s.mode(), Mode::RobotAuthoring);
  auto bad = s.assign_robot_action(robot_clip(2.0));
  EXPECT_EQ(bad.error().code, hc::ErrorCode::InvalidArgument);
  EXPECT_EQ(s.mode(), Mode::RobotAuthoring);
  ASSERT_TRUE(s.assign_robot_action(robot_clip(1.0)));
  EXPECT_EQ(s.mode(), Mode::Observation);

  ASSERT_TRUE(s.preview());
  auto pf = s.preview_at(0.5);
  ASSERT_TRUE(pf);
  ASSERT_EQ(pf->robot_q.size(), 2u);
  ASSERT_TRUE(pf->robot_q[0].has_value());
  EXPECT_NEAR((*pf->robot_q[0])(0), 5.0, 0.2);
  EXPECT_FALSE(pf->robot_q[1].has_value());
  EXPECT_EQ(s.preview_at(99.0).error().code, hc::ErrorCode::OutOfRange);
  ASSERT_TRUE(s.stop_preview());

  ASSERT_TRUE(s.act());
  std::size_t setpoints = 0;
  for (std::size_t k = 0; k < 60; ++k) {
    auto ev = s.push(s.task().clip.frames[k]);
    ASSERT_TRUE(ev);
    for (const auto& e : *ev)
      if (auto* c = std::get_if<hc::RobotCommand>(&e); c && c->robot == "arm") ++setpoints;
  }
  EXPECT_GT(setpoints, 50u);
  ASSERT_TRUE(s.stop_action());
  EXPECT_EQ(s.mode(), Mode::Observation);
}

namespace {
// Records frames k = 0..n-1 at 90 Hz starting at t0 (any clock), right hand x = amplitude x sin.
void record_wave(hc::AuthoringSession& s, int n, double t0, double amplitude) {
  for (int k = 0; k < n; ++k) {
    hc::MotionFrame f;
    f.t = t0 + k / 90.0;
    f.v(6) = amplitude * std::sin(k / 10.0);
    ASSERT_TRUE(s.record(f));
  }
}
}  // namespace

TEST_F(SessionTest, RecordedExampleIsAddedToTheTriggerGroup) {
  record_line(3.0);
  ASSERT_TRUE(s.finish_recording());
  ASSERT_TRUE(s.group("arm", {"wave", hc::GroupType::Trigger, 10, 100}));
  ASSERT_TRUE(s.group("arm", {"carry", hc::GroupType::Synchronize, 100, 200}));
  ASSERT_TRUE(s.record_example("arm", 0));
  EXPECT_EQ(s.mode(), Mode::HumanAuthoring);
  record_wave(s, 120, 50.0, 0.7);
  ASSERT_TRUE(s.finish_recording());
  EXPECT_EQ(s.mode(), Mode::Observation);
  EXPECT_EQ(s.task().clip.size(), 271u);  // the clip itself is unchanged
  const auto& g = s.task().robots[0].groups()[0];
  ASSERT_EQ(g.examples.size(), 1u);
  ASSERT_EQ(g.examples[0].size(), 120u);  // recorded at the clip rate: kept frame for frame
  EXPECT_NEAR(g.examples[0][30](6), 0.7 * std::sin(3.0), 1e-9);
  ASSERT_TRUE(s.clear_examples("arm", 0));
  EXPECT_TRUE(s.task().robots[0].groups()[0].examples.empty());
}

TEST_F(SessionTest, ExampleErrorsLeaveTheTaskUnchanged) {
  record_line(3.0);
  ASSERT_TRUE(s.finish_recording());
  ASSERT_TRUE(s.group("arm", {"wave", hc::GroupType::Trigger, 10, 100}));
  ASSERT_TRUE(s.group("arm", {"carry", hc::GroupType::Synchronize, 100, 200}));
  EXPECT_EQ(s.record_example("arm", 1).error().code, hc::ErrorCode::InvalidArgument);  // not a trigger
  EXPECT_EQ(s.record_example("arm", 2).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.record_example("nobody", 0).error().code, hc::ErrorCode::NotFound);
  EXPECT_EQ(s.clear_examples("arm", 5).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.mode(), Mode::Observation);
  // Nothing recorded: an error, and back in Observation (the clip's own recording would stay).
  ASSERT_TRUE(s.record_example("arm", 0));
  EXPECT_EQ(s.finish_recording().error().code, hc::ErrorCode::EmptyClip);
  EXPECT_EQ(s.mode(), Mode::Observation);
  // 20 frames for a 90-frame group: below 0.25 x its length. Dropped, back in Observation.
  ASSERT_TRUE(s.record_example("arm", 0));
  record_wave(s, 20, 0.0, 0.7);
  auto st = s.finish_recording();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, hc::ErrorCode::OutOfRange);
  EXPECT_NE(st.error().message.find("0.25"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("dropped"), std::string::npos) << st.error().message;
  EXPECT_EQ(s.mode(), Mode::Observation);
  EXPECT_TRUE(s.task().robots[0].groups()[0].examples.empty());
  // Longer than 4 x the group: dropped too.
  ASSERT_TRUE(s.record_example("arm", 0));
  record_wave(s, 361, 0.0, 0.7);
  EXPECT_EQ(s.finish_recording().error().code, hc::ErrorCode::OutOfRange);
  // At most kMaxExamples.
  for (std::size_t i = 0; i < hc::kMaxExamples; ++i) {
    ASSERT_TRUE(s.record_example("arm", 0));
    record_wave(s, 90, 0.0, 0.7);
    ASSERT_TRUE(s.finish_recording());
  }
  EXPECT_EQ(s.record_example("arm", 0).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.task().robots[0].groups()[0].examples.size(), hc::kMaxExamples);
  // A group given with examples is refused: they go through add_example's checks.
  hc::Group g{"pre", hc::GroupType::Trigger, 220, 260};
  g.examples.push_back(std::vector<hc::Vec9>(40, hc::Vec9::Zero()));
  EXPECT_EQ(s.group("arm", g).error().code, hc::ErrorCode::InvalidArgument);
}
