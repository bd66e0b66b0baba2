#include <gtest/gtest.h>

#include "hrc/launch/restart_policy.hpp"

using namespace hrc::launch;
using namespace std::chrono_literals;
using Action = Decision::Action;

namespace {

TimePoint at(Millis t) { return TimePoint{} + t; }

Termination exit_code(int code) { return {code, 0, false}; }
Termination signal(int sig) { return {0, sig, false}; }

/// (mode, how it ended) -> restart or not.
struct ModeCase {
  const char* label;
  RestartMode mode;
  Termination how;
  Action expected;
};

class RestartModeTable : public testing::TestWithParam<ModeCase> {};

TEST_P(RestartModeTable, DecidesPerMode) {
  const auto& c = GetParam();
  RestartTracker t({c.mode});
  t.on_start(at(0ms));
  EXPECT_EQ(t.on_exit(c.how, at(1000ms)).action, c.expected) << c.label;
}

INSTANTIATE_TEST_SUITE_P(
    Modes, RestartModeTable,
    testing::Values(ModeCase{"never_exit0", RestartMode::Never, exit_code(0), Action::Done},
                    ModeCase{"never_exit1", RestartMode::Never, exit_code(1), Action::Done},
                    ModeCase{"never_sigkill", RestartMode::Never, signal(9), Action::Done},
                    ModeCase{"onfailure_exit0", RestartMode::OnFailure, exit_code(0), Action::Done},
                    ModeCase{"onfailure_exit1", RestartMode::OnFailure, exit_code(1), Action::Restart},
                    ModeCase{"onfailure_exit2", RestartMode::OnFailure, exit_code(2), Action::Restart},
                    ModeCase{"onfailure_sigkill", RestartMode::OnFailure, signal(9), Action::Restart},
                    ModeCase{"onfailure_sigterm_external", RestartMode::OnFailure, signal(15), Action::Restart},
                    ModeCase{"onfailure_own_stop", RestartMode::OnFailure, {0, 15, true}, Action::Done},
                    ModeCase{"always_exit0", RestartMode::Always, exit_code(0), Action::Restart},
                    ModeCase{"always_exit1", RestartMode::Always, exit_code(1), Action::Restart},
                    ModeCase{"always_sigkill", RestartMode::Always, signal(9), Action::Restart},
                    ModeCase{"always_own_stop", RestartMode::Always, {0, 15, true}, Action::Done},
                    ModeCase{"always_own_stop_killed", RestartMode::Always, {0, 9, true}, Action::Done},
                    // Exit 4: another process holds the role.
                    ModeCase{"never_conflict", RestartMode::Never, exit_code(4), Action::Done},
                    ModeCase{"onfailure_conflict", RestartMode::OnFailure, exit_code(4), Action::Done},
                    ModeCase{"always_conflict", RestartMode::Always, exit_code(4), Action::Standby},
                    ModeCase{"always_conflict_own_stop", RestartMode::Always, {4, 0, true}, Action::Done}),
    [](const testing::TestParamInfo<ModeCase>& p) { return p.param.label; });

struct RestartTrackerTest : testing::Test {
  RestartPolicy policy{RestartMode::OnFailure, 5, 60'000ms, 200ms, 1000ms};
  RestartTracker tracker{policy};
  Millis now{0};

  /// Starts, runs for `run`, fails; returns the decision.
  Decision fail_after(Millis run) {
    tracker.on_start(at(now));
    now += run;
    return tracker.on_exit(exit_code(1), at(now));
  }
};

TEST_F(RestartTrackerTest, BackoffDoublesUpToTheCap) {
  std::vector<Millis> delays;
  for (int i = 0; i < 5; ++i) {
    auto d = fail_after(10ms);
    ASSERT_EQ(d.action, Action::Restart);
    EXPECT_EQ(d.restart, i + 1);
    delays.push_back(d.delay);
    now += d.delay;
  }
  EXPECT_EQ(delays, (std::vector<Millis>{200ms, 400ms, 800ms, 1000ms, 1000ms}));
}

TEST_F(RestartTrackerTest, GivesUpWhenIntensityExhaustedWithinPeriod) {
  for (int i = 0; i < 5; ++i) ASSERT_EQ(fail_after(100ms).action, Action::Restart);
  auto d = fail_after(100ms);
  EXPECT_EQ(d.action, Action::GiveUp);
  EXPECT_NE(d.reason.find("max_restarts 5"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("period_s 60"), std::string::npos) << d.reason;
}

TEST_F(RestartTrackerTest, SlidingWindowForgetsOldRestarts) {
  for (int i = 0; i < 5; ++i) ASSERT_EQ(fail_after(5'000ms).action, Action::Restart);  // at 5,10,...,25 s
  now = 65'000ms;  // exit at 66 s: the restart at 5 s has left the window, 4 remain
  auto d = fail_after(1'000ms);
  EXPECT_EQ(d.action, Action::Restart);
  EXPECT_EQ(d.restart, 5);
  EXPECT_EQ(tracker.total_restarts(), 6);
}

TEST_F(RestartTrackerTest, LongRunResetsBackoffAndWindow) {
  for (int i = 0; i < 4; ++i) ASSERT_EQ(fail_after(10ms).action, Action::Restart);
  auto d = fail_after(61'000ms);  // healthy for longer than period_s
  ASSERT_EQ(d.action, Action::Restart);
  EXPECT_EQ(d.delay, 200ms);
  EXPECT_EQ(d.restart, 1);
}

TEST_F(RestartTrackerTest, ZeroMaxRestartsGivesUpAtOnce) {
  tracker = RestartTracker({RestartMode::OnFailure, 0, 60'000ms, 200ms, 1000ms});
  EXPECT_EQ(fail_after(10ms).action, Action::GiveUp);
}

TEST_F(RestartTrackerTest, CleanExitIsDoneWithReason) {
  tracker.on_start(at(0ms));
  auto d = tracker.on_exit(exit_code(0), at(10ms));
  EXPECT_EQ(d.action, Action::Done);
  EXPECT_NE(d.reason.find("exited cleanly"), std::string::npos);
}

TEST_F(RestartTrackerTest, AConflictIsNotRestartedUnderOnFailure) {
  tracker.on_start(at(0ms));
  const auto d = tracker.on_exit(exit_code(4), at(1100ms));
  EXPECT_EQ(d.action, Action::Done);
  EXPECT_NE(d.reason.find("another process holds its role (exit 4); restarting cannot help while it runs"),
            std::string::npos) << d.reason;
  EXPECT_EQ(tracker.total_restarts(), 0);
}

TEST_F(RestartTrackerTest, UnderAlwaysAConflictWaitsAsAStandbyWithoutUsingUpTheIntensity) {
  // Every backoff_max (1000 ms here), however often; a failure after it still gets the normal
  // backoff (200 ms first) and intensity.
  tracker = RestartTracker({RestartMode::Always, 2, 60'000ms, 200ms, 1000ms});
  for (int i = 0; i < 10; ++i) {
    tracker.on_start(at(now));
    now += 1100ms;
    const auto d = tracker.on_exit(exit_code(4), at(now));
    ASSERT_EQ(d.action, Action::Standby) << i;
    EXPECT_EQ(d.delay, 1000ms);
    EXPECT_NE(d.reason.find("standby"), std::string::npos) << d.reason;
    now += d.delay;
  }
  EXPECT_EQ(tracker.total_restarts(), 0);
  EXPECT_EQ(tracker.restarts_in_window(), 0);
  auto d = fail_after(100ms);
  EXPECT_EQ(d.action, Action::Restart);
  EXPECT_EQ(d.delay, 200ms);
  EXPECT_EQ(d.restart, 1);
}

TEST(RestartMode, ParsesAndPrints) {
  for (auto m : {RestartMode::Never, RestartMode::OnFailure, RestartMode::Always})
    EXPECT_EQ(parse_restart_mode(to_string(m)), m);
  EXPECT_FALSE(parse_restart_mode("sometimes"));
}

}  // namespace
