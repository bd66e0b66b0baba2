// Teaching from a miss: locating the missed performance in the recent stream (hand-computed), the
// model firing and learning it, and the session storing it with the task.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/authoring_fsm.hpp"
#include "core/performance_locator.hpp"
#include "trigger_test_fixtures.hpp"

namespace hc = hrc::collaboration;
using namespace hrc::collaboration::trigger_fixtures;

TEST(PerformanceLocatorTest, FindsTheBestStretchEndingInTheSearchedPart) {
  // Template (0..3, 0); stream: three frames at (9, 9), the template exactly (frames 3..6), three
  // at (9, 9). The exact match costs 0. A match ending at frame 8 or later must also cover frames
  // 7 and 8, each at least |(9, 9) - (3, 0)| = sqrt(117) from every template point; the best is the
  // exact match followed by two horizontal steps: 2 sqrt(117) / 4 per template sample, frames 3..8.
  const std::vector<std::vector<hc::Vec2>> curves{{{0, 0}, {1, 0}, {2, 0}, {3, 0}}};
  std::vector<hc::Vec9> stream(3, at(9, 9));
  for (int x = 0; x < 4; ++x) stream.push_back(at(x, 0));
  for (int k = 0; k < 3; ++k) stream.push_back(at(9, 9));
  const auto exact = hc::locate_performance(first_two(), curves, stream, 0, 1.0);
  ASSERT_TRUE(exact);
  EXPECT_EQ(exact->begin, 3u);
  EXPECT_EQ(exact->end, 7u);
  EXPECT_NEAR(exact->cost, 0.0, 1e-12);
  // The match ends at frame 8; frames 7 and 8 hold one pose, so the stretch returned keeps only the
  // first of them (held ends are cut) and ends before earliest_end: frames 3..7.
  const auto late = hc::locate_performance(first_two(), curves, stream, 8, 1.0);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->begin, 3u);
  EXPECT_EQ(late->end, 8u);
  EXPECT_NEAR(late->cost, 2.0 * std::sqrt(117.0) / 4.0, 1e-12);
  // At least 1.5 x 4 = 6 frames: the best match ending at any frame starts at the template (frame
  // 3), and after frame 7 the stream only holds (9, 9). Without that held pose no match lasts 6
  // frames, so there is no performance (the held frames made one before they were cut).
  EXPECT_FALSE(hc::locate_performance(first_two(), curves, stream, 0, 1.5));
  EXPECT_FALSE(hc::locate_performance(first_two(), curves, stream, stream.size(), 1.0));
  EXPECT_FALSE(hc::locate_performance(first_two(), {}, stream, 0, 1.0));
  // A stream that only holds poses near the template has no performance in it: a stretch of
  // (3, 0) costs (3 + 2 + 1 + 0) / 4 = 1.5 per sample but does not move (extent 0 < kTeachMinExtent).
  const std::vector<hc::Vec9> held(12, at(3, 0));
  EXPECT_FALSE(hc::locate_performance(first_two(), curves, held, 0, 1.0));
  // The template performed at half its size moves widely enough (extent 0.5) and is found.
  std::vector<hc::Vec9> small(3, at(1.5, 0));
  for (int x = 0; x < 4; ++x) small.push_back(at(0.5 * x, 0));
  const auto half = hc::locate_performance(first_two(), curves, small, 0, 1.0);
  ASSERT_TRUE(half);
  EXPECT_NEAR(half->extent, 0.5, 1e-9);
}

namespace {
hc::AuthoredTask arc_task() { return semicircle_arc_task("teach"); }
// Pushes frames at 90 Hz from time t0; returns the times of the TriggerFired events.
std::vector<double> act(hc::CollaborationModel& m, const std::vector<hc::Vec9>& f, double t0) {
  std::vector<double> out;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (const auto& e : m.push(hc::MotionFrame{t0 + static_cast<double>(i) / 90.0, f[i]}))
      if (const auto* t = std::get_if<hc::TriggerFired>(&e)) out.push_back(t->time);
  return out;
}
std::size_t count_fired(const std::vector<hc::Event>& ev, std::size_t group) {
  std::size_t n = 0;
  for (const auto& e : ev)
    if (const auto* t = std::get_if<hc::TriggerFired>(&e)) n += t->group == group;
  return n;
}
}  // namespace

TEST(TeachMissedTest, TheMissedGestureFiresAndIsRecognisedNextTime) {
  // The user performs the lower semicircle, which the upper one never detects (as in
  // MultiTemplateTest). "Missed": the group fires now and the lower semicircle is located in the
  // last 2 s; learnt as an example, the next lower semicircle fires by itself near its end.
  auto model = hc::CollaborationModel::create(arc_task(), {});
  ASSERT_TRUE(model) << model.error().message;
  const auto down = semicircle_frames(-1.0, 40);  // 40 still, 60 moving (frames 40..99), 40 still
  EXPECT_TRUE(act(*model, down, 0.0).empty());
  std::vector<hc::Event> ev;
  auto found = model->teach_missed("arm", ev);
  ASSERT_TRUE(found) << found.error().message;
  EXPECT_EQ(count_fired(ev, 1), 1u);
  EXPECT_EQ(model->current_groups()[0], 2u);  // "arc" completed, the last Empty group is active
  ASSERT_TRUE(*found);
  const auto& perf = **found;
  EXPECT_EQ(perf.robot, "arm");
  EXPECT_EQ(perf.group, 1u);
  // The located stretch is the moving part (60 frames; still frames at its ends would lie on the
  // template's end points), about 0.38 m per sample from the template: far above a x spread.
  ASSERT_GE(perf.frames.size(), 55u);
  ASSERT_LE(perf.frames.size(), 70u);
  EXPECT_GT(perf.cost, 0.3);
  bool has_bottom = false;
  for (const auto& v : perf.frames) has_bottom = has_bottom || v(7) < -0.29;
  EXPECT_TRUE(has_bottom);
  ASSERT_TRUE(model->set_current_group("arm", 0));
  EXPECT_TRUE(act(*model, down, 10.0).empty());  // not learnt yet: missed again
  ASSERT_TRUE(model->add_example("arm", 1, perf.frames));
  ASSERT_TRUE(model->set_current_group("arm", 0));
  const auto again = act(*model, down, 20.0);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NEAR(again[0], 20.0 + 99.0 / 90.0, 0.2);
}

TEST(TeachMissedTest, ErrorsNameTheRobotOrTheGroupAndFireNothing) {
  auto model = hc::CollaborationModel::create(arc_task(), {});
  ASSERT_TRUE(model) << model.error().message;
  act(*model, semicircle_frames(-1.0, 0), 0.0);
  std::vector<hc::Event> ev;
  auto nobody = model->teach_missed("nobody", ev);
  ASSERT_FALSE(nobody);
  EXPECT_EQ(nobody.error().code, hc::ErrorCode::NotFound);
  ASSERT_TRUE(model->set_current_group("arm", 2));  // the last Empty group: no Trigger follows
  auto none = model->teach_missed("arm", ev);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, hc::ErrorCode::NotAllowed);
  EXPECT_NE(none.error().message.find("group 2"), std::string::npos) << none.error().message;
  ASSERT_TRUE(model->set_current_group("arm", 3));
  auto done = model->teach_missed("arm", ev);
  ASSERT_FALSE(done);
  EXPECT_NE(done.error().message.find("completed"), std::string::npos) << done.error().message;
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(model->add_example("arm", 0, semicircle_frames(-1.0, 0)).error().code, hc::ErrorCode::OutOfRange);
}

TEST(TeachMissedTest, TheSessionStoresThePerformanceWithTheTask) {
  hc::AuthoringSession s(arc_task());
  auto wrong_mode = s.teach_missed("arm");
  ASSERT_FALSE(wrong_mode);
  EXPECT_EQ(wrong_mode.error().code, hc::ErrorCode::NotAllowed);
  ASSERT_TRUE(s.act());
  const auto down = semicircle_frames(-1.0, 40);
  for (std::size_t i = 0; i < down.size(); ++i) ASSERT_TRUE(s.push(hc::MotionFrame{static_cast<double>(i) / 90.0, down[i]}));
  auto out = s.teach_missed("arm");
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_TRUE(out->stored) << out->note;
  EXPECT_EQ(count_fired(out->events, 1), 1u);
  EXPECT_NE(out->note.find("example 1 of group 'arc'"), std::string::npos) << out->note;
  EXPECT_NE(out->note.find("to undo: clear_examples step_index=0 example=1"), std::string::npos) << out->note;
  ASSERT_EQ(s.task().robots[0].groups()[0].examples.size(), 1u);
  EXPECT_EQ(s.task().current_group, std::vector<std::size_t>{2});
  EXPECT_EQ(s.mode(), hc::Mode::Action);
  // Nothing performed since: the next teach has no Trigger group to wait for (only Empty is left).
  EXPECT_EQ(s.teach_missed("arm").error().code, hc::ErrorCode::NotAllowed);
  EXPECT_EQ(s.task().robots[0].groups()[0].examples.size(), 1u);
}

TEST(TeachMissedTest, APerformanceTheGroupAlreadyMatchesFiresButIsNotStored) {
  // The authored upper semicircle, 80 % performed: it matches the group within its threshold, and
  // the detector waits for the end (the end gate). "Missed" fires the group; the stretch scores
  // below 1, so it teaches nothing about the gesture's shape and the task is unchanged.
  hc::AuthoringSession s(arc_task());
  ASSERT_TRUE(s.act());
  const auto up = semicircle_frames(1.0, 40);
  for (std::size_t i = 0; i < 40 + 48; ++i) {
    auto ev = s.push(hc::MotionFrame{static_cast<double>(i) / 90.0, up[i]});
    ASSERT_TRUE(ev);
    ASSERT_EQ(count_fired(*ev, 1), 0u) << "fired by itself at frame " << i;
  }
  auto out = s.teach_missed("arm");
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_EQ(count_fired(out->events, 1), 1u);
  EXPECT_FALSE(out->stored);
  EXPECT_NE(out->note.find("already matches the group"), std::string::npos) << out->note;
  EXPECT_TRUE(s.task().robots[0].groups()[0].examples.empty());
}

TEST(TeachMissedTest, AGroupWithTheMostExamplesFiresButTheTaskIsUnchanged) {
  // "arc" already has kMaxExamples examples (copies of the authored arc): the lower semicircle is
  // located and the group fires, but the example is refused and the note names the limit.
  auto task = arc_task();
  const auto up = semicircle_frames(1.0, 0);
  for (std::size_t k = 0; k < hc::kMaxExamples; ++k) ASSERT_TRUE(task.robots[0].add_example(0, up, task.clip.rate_hz));
  hc::AuthoringSession s(task);
  ASSERT_TRUE(s.act());
  const auto down = semicircle_frames(-1.0, 40);
  for (std::size_t i = 0; i < down.size(); ++i) ASSERT_TRUE(s.push(hc::MotionFrame{static_cast<double>(i) / 90.0, down[i]}));
  auto out = s.teach_missed("arm");
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_EQ(count_fired(out->events, 1), 1u);
  EXPECT_FALSE(out->stored);
  EXPECT_NE(out->note.find("not stored"), std::string::npos) << out->note;
  EXPECT_NE(out->note.find("10 examples"), std::string::npos) << out->note;
  EXPECT_EQ(s.task().robots[0].groups()[0].examples.size(), hc::kMaxExamples);
}

TEST(TeachMissedTest, ALateCommandFindsThePerformanceNotThePoseHeldAfterIt) {
  // 40 frames still, the lower semicircle (frames 40..99), then 4 s standing still at its end pose,
  // then "missed". Before held ends were cut, the 2 s search stored the semicircle with 2 s of
  // standing still after it (241 frames).
  const auto down = semicircle_frames(-1.0, 40);
  std::vector<hc::Vec9> late(down.begin(), down.begin() + 100);
  late.insert(late.end(), 360, down.back());
  const auto session_after = [&](double within) {
    auto s = std::make_unique<hc::AuthoringSession>(arc_task());
    EXPECT_TRUE(s->act());
    for (std::size_t i = 0; i < late.size(); ++i) EXPECT_TRUE(s->push(hc::MotionFrame{static_cast<double>(i) / 90.0, late[i]}));
    return std::make_pair(std::move(s), s->teach_missed("arm", within));
  };
  // The default 2 s: the group fires (the user said so), nothing is stored, and the note says when
  // the best match ended and what to say instead.
  auto [s2, out2] = session_after(hc::kTeachSearchSeconds);
  ASSERT_TRUE(out2) << out2.error().message;
  EXPECT_EQ(count_fired(out2->events, 1), 1u);
  EXPECT_FALSE(out2->stored);
  EXPECT_NE(out2->note.find("ended 4 s before the command"), std::string::npos) << out2->note;
  EXPECT_NE(out2->note.find("before the last 2 s"), std::string::npos) << out2->note;
  EXPECT_NE(out2->note.find("within=5"), std::string::npos) << out2->note;
  EXPECT_TRUE(s2->task().robots[0].groups()[0].examples.empty());
  // within=6: the semicircle itself is stored, without the pose held after it.
  auto [s6, out6] = session_after(6.0);
  ASSERT_TRUE(out6) << out6.error().message;
  EXPECT_TRUE(out6->stored) << out6->note;
  EXPECT_NE(out6->note.find("ended 4 s before the command"), std::string::npos) << out6->note;
  const auto& ex = s6->task().robots[0].groups()[0].examples;
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_GE(ex[0].size(), 55u);  // the 60 moving frames
  EXPECT_LE(ex[0].size(), 62u);
  // A window outside (0, 30] s is refused before anything fires.
  for (double bad : {0.0, -1.0, 31.0, std::nan("")}) {
    auto [sb, outb] = session_after(bad);
    ASSERT_FALSE(outb);
    EXPECT_EQ(outb.error().code, hc::ErrorCode::OutOfRange);
    EXPECT_NE(outb.error().message.find("within="), std::string::npos) << outb.error().message;
    EXPECT_EQ(sb->task().current_group, std::vector<std::size_t>{1}) << "fired for within=" << bad;  // still awaits 'arc'
  }
}

TEST(TeachMissedTest, ATaughtExampleIsUndoneWhileActingAndTheGroupMissesAgain) {
  // The lower semicircle is taught (example 1 of 'arc'); acted again from the start, it fires by
  // itself. Dropping example 1 while acting rebuilds the running detector without it: the lower
  // semicircle is missed again, and the task has no example left.
  const auto down = semicircle_frames(-1.0, 40);
  const auto perform = [&](hc::AuthoringSession& s) {
    std::size_t fired = 0;
    for (std::size_t i = 0; i < down.size(); ++i) {
      auto ev = s.push(hc::MotionFrame{static_cast<double>(i) / 90.0, down[i]});
      EXPECT_TRUE(ev);
      if (ev) fired += count_fired(*ev, 1);
    }
    return fired;
  };
  hc::AuthoringSession s(arc_task());
  ASSERT_TRUE(s.act());
  EXPECT_EQ(perform(s), 0u);
  auto taught = s.teach_missed("arm");
  ASSERT_TRUE(taught) << taught.error().message;
  ASSERT_TRUE(taught->stored) << taught->note;
  // Errors change nothing.
  EXPECT_EQ(s.clear_examples("arm", 0, 2).error().code, hc::ErrorCode::OutOfRange);  // 'arc' has 1 example
  EXPECT_NE(s.clear_examples("arm", 0, 2).error().message.find("has 1 examples; there is no example 2"), std::string::npos);
  EXPECT_EQ(s.clear_examples("arm", 0, 0).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.clear_examples("arm", 5).error().code, hc::ErrorCode::OutOfRange);
  EXPECT_EQ(s.clear_examples("nobody", 0).error().code, hc::ErrorCode::NotFound);
  ASSERT_EQ(s.task().robots[0].groups()[0].examples.size(), 1u);
  auto stored = s.task();  // as saved, acted again from its start
  stored.current_group.clear();
  stored.current_progress.clear();
  hc::AuthoringSession again(stored);
  ASSERT_TRUE(again.act());
  EXPECT_EQ(perform(again), 1u);
  hc::AuthoringSession undone(stored);
  ASSERT_TRUE(undone.act());
  ASSERT_TRUE(undone.clear_examples("arm", 0, 1));  // while acting
  EXPECT_EQ(undone.mode(), hc::Mode::Action);
  EXPECT_TRUE(undone.task().robots[0].groups()[0].examples.empty());
  EXPECT_EQ(perform(undone), 0u);
}

TEST(TeachMissedTest, ExamplesChangedWhileActingKeepTheExpectedTimeOfTheGesture) {
  // With expected-time acceptance (model.expect_max_score), a gesture that scores a little above 1
  // fires when it ends at its authored time. Changing the group's examples while acting rebuilds
  // its detector; the rebuilt one must be told the expected time again, or the gesture is missed.
  // The user performs the authored arc 1.35x larger, at the authored timing (20 still frames, then
  // the arc): plain, it scores above 1 and does not fire; with the prior (S 1.5) it does.
  const auto performance = [] {
    std::vector<hc::Vec9> f;
    for (const auto& v : semicircle_frames(1.0, 20)) f.push_back(1.35 * v);
    f.insert(f.end(), 60, f.back());  // held: a raised-level candidate waits relative_confirm_s (0.5 s)
    return f;
  }();
  const auto fired = [&](const hc::ModelConfig& cfg, bool change_examples) {
    auto model = hc::CollaborationModel::create(arc_task(), cfg);
    EXPECT_TRUE(model) << model.error().message;
    std::size_t n = 0;
    double lowest = 1e9;
    for (std::size_t i = 0; i < performance.size(); ++i) {
      if (change_examples && i == 5) {  // 'arc' is watched ahead by now: its prior is armed
        EXPECT_TRUE(model->set_examples("arm", 1, {}));
      }
      for (const auto& e : model->push(hc::MotionFrame{static_cast<double>(i) / 90.0, performance[i]}))
        n += std::holds_alternative<hc::TriggerFired>(e);
      if (const auto sc = model->trigger_score(0)) lowest = std::min(lowest, sc->score);
    }
    return std::make_pair(n, lowest);
  };
  hc::ModelConfig plain;
  plain.trigger.a = 0.4;
  const auto [plain_fired, plain_lowest] = fired(plain, false);
  ASSERT_EQ(plain_fired, 0u) << "lowest score " << plain_lowest;
  ASSERT_GT(plain_lowest, 1.0);
  ASSERT_LT(plain_lowest, 1.5);
  hc::ModelConfig prior = plain;
  prior.trigger.expect_max_score = 1.5;
  prior.trigger.expect_tolerance = 0.3;
  EXPECT_EQ(fired(prior, false).first, 1u);
  EXPECT_EQ(fired(prior, true).first, 1u) << "the rebuilt detector lost the expected time";
}
