// JSON persistence of authored tasks (round trip, errors) and take file parsing errors; the
// database store is tested in test_collab_store.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "core/collaboration_model.hpp"
#include "core/recording_draft.hpp"
#include "core/task_json.hpp"
#include "core/take_generator.hpp"
#include "core/take_io.hpp"
#include "authored_task_fixture.hpp"

namespace hc = hrc::collaboration;
namespace fs = std::filesystem;
using hc::testing::make_task;

TEST(TaskJsonTest, RoundTripKeepsEverything) {
  const auto t = make_task();
  auto back = hc::task_from_json(hc::task_to_json(t));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->name, t.name);
  ASSERT_EQ(back->clip.size(), t.clip.size());
  EXPECT_TRUE(back->clip.frames[123].v.isApprox(t.clip.frames[123].v));
  ASSERT_EQ(back->robots.size(), 2u);
  EXPECT_EQ(back->robots[1].robot(), "cam");
  ASSERT_EQ(back->robots[0].groups().size(), t.robots[0].groups().size());
  EXPECT_EQ(back->robots[0].groups()[4].begin, t.robots[0].groups()[4].begin);
  EXPECT_EQ(back->robots[0].groups()[4].type, t.robots[0].groups()[4].type);
  ASSERT_EQ(back->robots[0].actions().count(0), 1u);
  EXPECT_EQ(back->robots[0].actions().at(0).command, "pick_red");
  EXPECT_EQ(back->current_group, t.current_group);
}

TEST(TaskJsonTest, ErrorsNameTheField) {
  EXPECT_EQ(hc::task_from_json("{").error().code, hc::ErrorCode::Parse);
  EXPECT_NE(hc::task_from_json("{\"schema\":\"x\"}").error().message.find("schema"), std::string::npos);
  auto j = nlohmann::json::parse(hc::task_to_json(make_task()));
  j["robots"][0]["groups"][0]["end"] = 999999;
  auto r = hc::task_from_json(j.dump());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("robots[0].groups"), std::string::npos) << r.error().message;
  j = nlohmann::json::parse(hc::task_to_json(make_task()));
  j["clip"]["frames"][2] = {1, 2};
  EXPECT_NE(hc::task_from_json(j.dump()).error().message.find("clip.frames[2]"), std::string::npos);
}

TEST(TaskJsonTest, MaxSpeedupRoundTripsAndIsRangeChecked) {
  auto t = make_task();
  EXPECT_EQ(nlohmann::json::parse(hc::task_to_json(t)).count("trigger"), 0u);  // unset: not written
  EXPECT_FALSE(hc::task_from_json(hc::task_to_json(t))->max_speedup.has_value());
  t.max_speedup = 2;
  auto back = hc::task_from_json(hc::task_to_json(t));
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->max_speedup.has_value());
  EXPECT_EQ(*back->max_speedup, 2);
  auto j = nlohmann::json::parse(hc::task_to_json(t));
  for (const nlohmann::json& bad : {nlohmann::json(11), nlohmann::json(-1), nlohmann::json(2.5), nlohmann::json("2")}) {
    j["trigger"]["max_speedup"] = bad;
    auto r = hc::task_from_json(j.dump());
    ASSERT_FALSE(r) << bad.dump();
    EXPECT_NE(r.error().message.find("trigger.max_speedup"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("[1, 10]"), std::string::npos) << r.error().message;
  }
  j["trigger"] = {{"max_speedp", 2}};
  EXPECT_NE(hc::task_from_json(j.dump()).error().message.find("trigger.max_speedp"), std::string::npos);
  // The task's value overrides the model configuration (a valid task with 0 = off is accepted too).
  j["trigger"] = {{"max_speedup", 0}};
  ASSERT_TRUE(hc::task_from_json(j.dump()));
  t.max_speedup = 3;
  hc::ModelConfig cfg;
  cfg.trigger.max_speedup = 11;  // invalid in the config, but the task's 3 replaces it
  EXPECT_TRUE(hc::CollaborationModel::create(t, cfg));
  t.max_speedup.reset();
  auto bad = hc::CollaborationModel::create(t, cfg);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("max_speedup"), std::string::npos);
}

TEST(TaskJsonTest, TriggerExamplesRoundTripAndBadOnesNameTheField) {
  auto t = make_task();
  const auto& g0 = t.robots[0].groups()[0];
  ASSERT_EQ(g0.type, hc::GroupType::Trigger);
  std::vector<hc::Vec9> ex;
  for (std::size_t i = g0.begin; i < g0.end; i += 2) ex.push_back(t.clip.frames[i].v * 1.1);  // twice as fast
  ASSERT_TRUE(t.robots[0].add_example(0, ex, t.clip.rate_hz));
  EXPECT_EQ(nlohmann::json::parse(hc::task_to_json(t))["robots"][0]["groups"][1].count("examples"), 0u);
  auto back = hc::task_from_json(hc::task_to_json(t));
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->robots[0].groups()[0].examples.size(), 1u);
  ASSERT_EQ(back->robots[0].groups()[0].examples[0].size(), ex.size());
  EXPECT_TRUE(back->robots[0].groups()[0].examples[0][7].isApprox(ex[7]));
  EXPECT_TRUE(back->robots[1].groups()[0].examples.empty());
  // The task with its example is what the model compiles (two templates for the group).
  EXPECT_TRUE(hc::CollaborationModel::create(*back, {}));
  const auto bad = [&](const std::function<void(nlohmann::json&)>& edit, const std::string& field, const std::string& what) {
    auto j = nlohmann::json::parse(hc::task_to_json(t));
    edit(j["robots"][0]["groups"]);
    auto r = hc::task_from_json(j.dump());
    ASSERT_FALSE(r) << field;
    EXPECT_NE(r.error().message.find(field), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  };
  const std::string name = g0.name;
  bad([](auto& g) { g[0]["examples"][0][3] = {1, 2}; }, "groups[" + name + "].examples[0][3]", "9 values");
  bad([](auto& g) { g[0]["examples"][0][3][4] = "x"; }, "groups[" + name + "].examples[0][3]", "not a number");
  bad([](auto& g) { g[0]["examples"] = 5; }, "groups[" + name + "].examples", "array");
  bad([](auto& g) {
        auto& e = g[0]["examples"][0];
        e = nlohmann::json(std::vector<nlohmann::json>(e.begin(), e.begin() + 3));
      }, "groups[" + name + "].examples[0]", "0.25");
  std::size_t sync = 0;
  while (t.robots[0].groups()[sync].type != hc::GroupType::Synchronize) ++sync;
  bad([&](auto& g) { g[sync]["examples"] = g[0]["examples"]; }, ".examples[0]", "only trigger groups");
  EXPECT_EQ(t.robots[0].add_example(sync, ex, t.clip.rate_hz).error().code, hc::ErrorCode::InvalidArgument);
}

TEST(TakeIoTest, CsvErrorsNameLineAndField) {
  const std::string h = std::string(hc::kTakeCsvHeader) + "\n";
  EXPECT_NE(hc::parse_take_csv("a,b\n1,2\n", "x.csv").error().message.find("x.csv:1: bad header"), std::string::npos);
  auto r = hc::parse_take_csv(h + "0,0,0,0,0,0,0,0,0,0\n0.1,0,zz,0,0,0,0,0,0,0\n", "x.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("x.csv:3: field 'head_y'"), std::string::npos) << r.error().message;
  r = hc::parse_take_csv(h + "0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0\n", "x.csv");
  EXPECT_NE(r.error().message.find("x.csv:3: field 'left_x' missing"), std::string::npos) << r.error().message;
  r = hc::parse_take_csv(h + "0.2,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0,0,0\n", "x.csv");
  EXPECT_NE(r.error().message.find("field 't'"), std::string::npos);
  r = hc::parse_take_csv(h + "0,0,0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0,0,500\n", "x.csv");
  EXPECT_NE(r.error().message.find("outside [-100, 100]"), std::string::npos);
  auto ok = hc::parse_take_csv(h + "0,0,0,0,0,0,0,0,0,0\n0.1,1,2,3,4,5,6,7,8,9\n");
  ASSERT_TRUE(ok);
  EXPECT_DOUBLE_EQ(ok->frames[1].v(8), 9.0);
}

TEST(TakeIoTest, LabelErrorsNameFieldAndRange) {
  const auto span = std::make_optional(std::make_pair(0.0, 10.0));
  auto r = hc::parse_labels_json(R"({"groups":[{"name":"w","start":1,"end":2}]})", "l.json", span);
  EXPECT_NE(r.error().message.find("l.json: groups[0].type"), std::string::npos);
  r = hc::parse_labels_json(R"({"groups":[{"name":"w","type":"jump","start":1,"end":2}]})", "l.json", span);
  EXPECT_NE(r.error().message.find("allowed: trigger, synchronize"), std::string::npos);
  r = hc::parse_labels_json(R"({"groups":[{"name":"w","type":"trigger","start":1,"end":12}]})", "l.json", span);
  EXPECT_NE(r.error().message.find("groups[0].end = 12"), std::string::npos) << r.error().message;
  r = hc::parse_labels_json(R"({"groups":[{"name":"a","type":"trigger","start":1,"end":3},{"name":"b","type":"synchronize","start":2,"end":4}]})", "l.json", span);
  EXPECT_NE(r.error().message.find("overlaps"), std::string::npos);
  EXPECT_FALSE(hc::parse_labels_json("[1,2]", "l.json"));
  auto ok = hc::parse_labels_json(R"({"groups":[{"name":"wave","type":"trigger","start":1.2,"end":2.9},{"name":"carry","type":"synchronize","start":3.0,"end":8.1}]})");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->groups[1].type, hc::GroupType::Synchronize);
  EXPECT_NEAR(ok->groups[1].progress_at(5.55), 0.5, 1e-9);
}

TEST(TakeIoTest, WriteReadRoundTrip) {
  hc::GeneratorConfig g;
  g.users = 1;
  g.takes_per_user = 2;
  auto take = hc::generate_takes(g).value()[0][1];
  const fs::path dir = fs::temp_directory_path() / ("test_collab_takes_" + std::to_string(std::random_device{}()));
  ASSERT_TRUE(hc::write_take(take, dir));
  auto back = hc::read_take(dir / (take.name + ".csv"), dir / (take.name + ".json"));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->clip.size(), take.clip.size());
  EXPECT_NEAR(back->clip.rate_hz, 90.0, 0.01);
  EXPECT_EQ(back->labels.groups.size(), take.labels.groups.size());
  fs::remove_all(dir);
}

TEST(RecordingDraftTest, RoundTripAndErrorsNameTheField) {
  hc::RecordingDraft d{"assembly", {"arm", "cam"}, {}};
  for (int i = 0; i < 3; ++i) {
    hc::MotionFrame f;
    f.t = 0.1 * i + 1.0 / 3.0;
    f.v = hc::Vec9::Constant(0.25 * i + 1e-9);
    d.frames.frames.push_back(f);
  }
  const auto back = hc::draft_from_json(hc::draft_to_json(d));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->task, "assembly");
  EXPECT_EQ(back->robots, (std::vector<std::string>{"arm", "cam"}));
  ASSERT_EQ(back->frames.size(), 3u);
  EXPECT_EQ(back->frames.frames[2].t, d.frames.frames[2].t);  // exactly: JSON numbers round-trip
  EXPECT_EQ(back->frames.frames[2].v, d.frames.frames[2].v);
  const auto error = [](const std::string& text) {
    auto r = hc::draft_from_json(text);
    return r ? std::string("parsed") : r.error().message;
  };
  EXPECT_NE(error("{").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error(R"({"task":"","robots":["arm"],"frames":[]})").find("'task'"), std::string::npos);
  EXPECT_NE(error(R"({"task":"t","robots":[],"frames":[]})").find("'robots'"), std::string::npos);
  EXPECT_NE(error(R"({"task":"t","robots":["arm"],"frames":[[0,1,2]]})").find("frames[0] must hold t and 9 values"),
            std::string::npos);
  EXPECT_NE(error(R"({"task":"t","robots":["arm"],"frames":[[0,0,0,0,0,0,0,0,0,"x"]]})").find("frames[0][9]"),
            std::string::npos);
  EXPECT_NE(error(R"({"task":"t","robots":["arm"],"frames":[[1,0,0,0,0,0,0,0,0,0],[1,0,0,0,0,0,0,0,0,0]]})")
                .find("frames[1]: times must increase"),
            std::string::npos);
}
