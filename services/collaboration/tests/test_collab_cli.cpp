// hrc-collab as a user runs it: eval-msrc12's two-fold report pools the held-out halves, and
// option errors name the option (skipped where the MSRC-12 data is absent); eval-generated with
// tracking dropouts; `tasks` on an SQLite store and copied to PostgreSQL.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>
#include <vector>
#include <string>

#include "authored_task_fixture.hpp"
#include "core/store/instance_lock.hpp"
#include "core/store/sql_connection.hpp"
#include "core/take_generator.hpp"
#include "core/take_io.hpp"
#include "core/task_json.hpp"
#include "core/task_store.hpp"
#include "postgres_server.hpp"

namespace {

std::filesystem::path msrc12_dir() { return std::filesystem::path(HRC_SHARED_DATA_DIR) / "msrc12-head-hands"; }

struct Run {
  int code;
  std::string output;  // stdout and stderr
};

Run run_exe(const std::string& exe, const std::string& args) {
  const std::string cmd = "'" + exe + "' " + args + " 2>&1";
  Run r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Run run_tool(const std::string& args) { return run_exe(HRC_COLLAB_TOOL, args); }
/// hrc-collab-tasks: hrc-collab tasks without the evaluation's libraries.
Run run_tasks(const std::string& args) { return run_exe(HRC_COLLAB_TASKS_TOOL, args); }

class CollabCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(msrc12_dir() / "sequences.csv")) GTEST_SKIP() << "no data at " << msrc12_dir();
    dir_ = std::filesystem::temp_directory_path() / ("hrc_collab_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  /// eval-msrc12 on the data with `options` and --report; its output, and the report (null if it failed).
  std::pair<std::string, nlohmann::json> eval_msrc12(const std::string& options, const std::string& name) {
    const auto report = dir_ / name;
    const auto r = run_tool("eval-msrc12 '" + msrc12_dir().string() + "' " + options + " --report '" + report.string() + "'");
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(report);
    return {r.output, r.code == 0 ? nlohmann::json::parse(in) : nlohmann::json()};
  }
  std::filesystem::path dir_;
};

}  // namespace

TEST_F(CollabCliTest, TwoFoldPoolsBothHeldOutHalvesAndEveryPersonOnce) {
  const auto [output, j] = eval_msrc12("--within --two-fold --max-pairs 3", "two_fold.json");
  ASSERT_FALSE(j.is_null());
  EXPECT_NE(output.find("both folds, held out (6 pairs"), std::string::npos) << output;
  ASSERT_EQ(j["folds"].size(), 2u);
  std::size_t total = 0, detected = 0, fals = 0, pairs = 0;
  std::set<std::string> held_out[2], trained[2];
  for (int f = 0; f < 2; ++f) {
    const auto& t = j["folds"][f]["test"]["triggers"];
    total += t["total"].get<std::size_t>();
    detected += t["detected"].get<std::size_t>();
    fals += t["false_detections"].get<std::size_t>();
    pairs += j["folds"][f]["test_pairs"].size();
    for (const auto& p : j["folds"][f]["test_pairs"]) held_out[f].insert(p["act"].get<std::string>());
    for (const auto& p : j["folds"][f]["train_pairs"]) trained[f].insert(p["act"].get<std::string>());
    EXPECT_FALSE(j["folds"][f].contains("samples"));  // pooled once, at the top
  }
  EXPECT_EQ(pairs, 6u);
  EXPECT_GT(total, 0u);
  EXPECT_EQ(j["test"]["triggers"]["total"], total);
  EXPECT_EQ(j["test"]["triggers"]["detected"], detected);
  EXPECT_EQ(j["test"]["triggers"]["false_detections"], fals);
  EXPECT_EQ(j["test"]["pairs"], 6);
  // The folds swap the halves: what one holds out, the other trains on.
  EXPECT_NE(j["folds"][0]["split"], j["folds"][1]["split"]);
  for (const auto& s : held_out[0]) EXPECT_EQ(held_out[1].count(s), 0u) << s;
  EXPECT_EQ(held_out[0], trained[1]);
  EXPECT_EQ(held_out[1], trained[0]);
  std::size_t errors = 0;
  for (int f = 0; f < 2; ++f) errors += j["folds"][f]["test"]["triggers"]["detected"].get<std::size_t>();
  EXPECT_EQ(j["samples"]["trigger_abs_error_ms_test"].size(), errors);
}

TEST_F(CollabCliTest, OtherGesturesRunEachHeldOutDetectorOverThePersonsOtherGestures) {
  // --other-gestures: each held-out author's detector over the same person's sequences of the
  // other gestures. No action points there: every firing counts, and the rate is firings / minutes.
  const auto [output, j] = eval_msrc12("--within --max-pairs 2 --other-gestures", "other.json");
  ASSERT_FALSE(j.is_null());
  EXPECT_NE(output.find("test, other gestures ("), std::string::npos) << output;
  const auto& o = j["test_other_gestures"];
  std::set<std::string> authors, persons;
  for (const auto& p : j["test_pairs"]) authors.insert(p["author"].get<std::string>());
  ASSERT_EQ(authors.size(), 2u);
  std::size_t others = 0;  // the other-gesture sequences of each author's person, from sequences.csv
  {
    std::ifstream csv(msrc12_dir() / "sequences.csv");
    std::string line;
    std::getline(csv, line);
    std::vector<std::pair<std::string, std::string>> rows;  // (person, gesture)
    while (std::getline(csv, line)) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
      rows.emplace_back(f[5], f[3]);
    }
    for (const auto& a : authors) {
      const std::string person = a.substr(a.rfind("_p") + 2), gesture = a.substr(a.find('_', a.find('_') + 1) + 1);
      const std::string g = gesture.substr(0, gesture.find_first_not_of("0123456789"));
      for (const auto& [p, gg] : rows) others += p == person && gg != g;
    }
  }
  EXPECT_EQ(o["pairs"].get<std::size_t>(), others);
  EXPECT_GT(o["minutes"].get<double>(), 0.0);
  EXPECT_NEAR(o["per_minute"].get<double>(), o["firings"].get<double>() / o["minutes"].get<double>(), 1e-9);
  std::size_t per_gesture = 0;
  for (const auto& [g, v] : o["per_gesture"].items()) per_gesture += v["firings"].get<std::size_t>();
  EXPECT_EQ(per_gesture, o["firings"].get<std::size_t>());
}

TEST_F(CollabCliTest, OptionErrorsNameTheOptionAndWriteNoReport) {
  const auto report = dir_ / "never.json";
  const std::string d = "'" + msrc12_dir().string() + "'";
  auto r = run_tool("eval-msrc12 " + d + " --within --two-fold --swap-split --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--two-fold"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--swap-split"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --templates 1 --consistency 0.5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--consistency needs --templates >= 2"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --consistency 1.5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--consistency"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --templates 3 --template-planes --teach-misses --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--template-planes needs --templates >= 2 and no --teach-misses"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --trim-keep 0.5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--trim-keep needs --trim-still"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --trim-still 0.6 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--trim-still = '0.6' must be a number in [0, 0.5]"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed-epochs 5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-epochs needs --embed"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-window 3 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-window = '3' must be a number in [4, 90]"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --tune --tune-library --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed without --fusion cannot use the gesture library"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed-adapt 50 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-adapt needs --embed"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-adapt 2.5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-adapt = '2.5' must be a whole number"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-adapt-share 0.5 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-adapt-share needs --embed-adapt"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-adapt 50 --embed-adapt-share 2 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-adapt-share = '2' must be a number in [0, 1]"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-adapt 50 --embed-adapt-lr 0 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-adapt-lr = '0' must be a number in (0, 1]"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --fusion --fusion-a 0 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--fusion-a = '0' must be a number in (0, 2]"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --tune --tune-fusion --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--tune-fusion needs --fusion"), std::string::npos) << r.output;
  r = run_tool("eval-msrc12 " + d + " --within --embed --embed-max-interval 0.2 --report '" + report.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--embed-max-interval = '0.2' must be a number in (0.2, 30]"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(report));
}

TEST(CollabCliUsageTest, HelpListsEveryCollabCommandAndTheServiceClientsSayWhereTheyAre) {
  auto r = run_tool("--help");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* c : {"eval ", "eval-msrc12", "generate", "eval-generated", "tasks", "author", "cmd", "watch", "record"})
    EXPECT_NE(r.output.find(c), std::string::npos) << c << " missing from:\n" << r.output;
  for (const char* c : {"cmd", "watch", "record"}) {  // DDS clients, not part of this tool
    r = run_tool(c);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(std::string("run 'hrc collab ") + c + "'"), std::string::npos) << r.output;
  }
  r = run_tool("frob");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown command 'frob'"), std::string::npos) << r.output;
}

TEST(CollabCliGeneratedTest, DropoutsAreReportedAndTheirOptionsChecked) {
  const auto dir = std::filesystem::temp_directory_path() / ("hrc_collab_cli_gen_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto read = [](const std::filesystem::path& f) { return nlohmann::json::parse(std::ifstream(f)); };
  const auto bridged = dir / "bridge.json", raw = dir / "raw.json";
  auto r = run_tool("eval-generated --users 2 --dropout 0.2 --report '" + bridged.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("% of acted frames untracked"), std::string::npos) << r.output;
  r = run_tool("eval-generated --users 2 --dropout 0.2 --gap-policy raw --report '" + raw.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto b = read(bridged), w = read(raw);
  EXPECT_NEAR(b["dropout"]["lost_frames_pct"].get<double>(), 20.0, 5.0);
  EXPECT_EQ(b["dropout"]["trigger_ends"].get<int>(), 144);  // 2 users x 12 pairs x 6 triggers
  EXPECT_EQ(b["params"]["gap_policy"], "bridge");
  EXPECT_EQ(w["params"]["gap_policy"], "raw");
  EXPECT_EQ(b["dropout"]["lost_frames_pct"], w["dropout"]["lost_frames_pct"]);  // the same takes
  EXPECT_GT(b["triggers"]["detected_pct"].get<double>(), w["triggers"]["detected_pct"].get<double>() + 30.0);

  const auto never = dir / "never.json";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--dropout 0.7", "option --dropout = '0.7' must be a number in [0, 0.5]"},
           {"--dropout 0.1 --dropout-min 2 --dropout-max 1", "option --dropout-max must be at least --dropout-min"},
           {"--gap-policy fly", "option --gap-policy = 'fly' (allowed: bridge, hold, raw)"},
           {"--max-gap 0", "option --max-gap = '0' must be a number in [0.001, 10]"},
           {"--max-gap 2 --max-bridge 1", "option --max-bridge must be at least --max-gap"}}) {
    r = run_tool("eval-generated --users 1 " + args + " --report '" + never.string() + "'");
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(never)) << args;
  }
  std::filesystem::remove_all(dir);
}

namespace {

/// A temporary directory with an SQLite store location and a task JSON file of make_task().
struct TasksDir {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hrc_collab_tasks_" + std::to_string(::getpid()));
  std::string db = (dir / "state" / "tasks.db").string();  // its directory is created by the tool
  std::filesystem::path task_file = dir / "assembly.json";
  TasksDir() {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(task_file) << hrc::collaboration::task_to_json(hrc::collaboration::testing::make_task());
  }
  ~TasksDir() { std::filesystem::remove_all(dir); }
  Run tasks(const std::string& args) const { return run_tasks(args + " --database '" + db + "'"); }
};

}  // namespace

namespace {
/// The two generated takes (the generator's least) of one user.
std::vector<hrc::collaboration::Take> one_user_takes(std::uint64_t seed) {
  hrc::collaboration::GeneratorConfig g;
  g.users = 1;
  g.takes_per_user = 2;
  g.seed = seed;
  return hrc::collaboration::generate_takes(g).value().front();
}
}  // namespace

TEST(CollabCliTasksTest, ImportListShowExportRemove) {
  TasksDir d;
  auto r = run_tool("tasks list --database '" + d.db + "'");  // hrc-collab tasks is the same command
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("no tasks in " + d.db), std::string::npos) << r.output;
  r = d.tasks("list");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("no tasks in " + d.db), std::string::npos) << r.output;
  r = d.tasks("import '" + d.task_file.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  r = d.tasks("import '" + d.task_file.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("task 'assembly' already exists in " + d.db + " (--replace replaces it)"), std::string::npos) << r.output;
  EXPECT_EQ(d.tasks("import '" + d.task_file.string() + "' --replace").code, 0);

  const auto task = hrc::collaboration::testing::make_task();
  const auto groups = [&](std::size_t i) { return std::to_string(task.robots[i].full_sequence(task.clip.size()).size()); };
  r = d.tasks("list");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 task in "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("assembly: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 robots, current group arm 3/" + groups(0) + ", cam 0/" + groups(1)), std::string::npos) << r.output;
  r = d.tasks("show assembly");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("robot 'arm' (" + groups(0) + " groups, current 3)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("robot action 'pick_red' of 1.00 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("> " + std::string(" 3")), std::string::npos) << "the current group is marked\n" << r.output;
  EXPECT_NE(r.output.find("hrc/collaboration (this one): arm 3, 0.00"), std::string::npos) << r.output;

  const auto out = d.dir / "out" / "exported.json";
  r = d.tasks("export assembly --out '" + out.string() + "'");
  EXPECT_NE(r.code, 0) << "the directory of --out does not exist";
  std::filesystem::create_directories(out.parent_path());
  r = d.tasks("export assembly --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  const auto exported = nlohmann::json::parse(in);
  EXPECT_EQ(exported, nlohmann::json::parse(hrc::collaboration::task_to_json(task)));

  r = d.tasks("remove assembly");
  ASSERT_EQ(r.code, 0) << r.output;
  r = d.tasks("remove assembly");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no task named 'assembly' in " + d.db), std::string::npos) << r.output;
  r = d.tasks("show assembly");
  EXPECT_EQ(r.code, 2);
}

TEST(CollabCliTasksTest, AuthorStoresALabelledTakesGroupsForEachRobot) {
  // A generated take written as CSV + labels JSON: `tasks author` stores its groups (each within a
  // frame or two of its labelled times) for both robots; then the refusals, which change nothing.
  namespace hc = hrc::collaboration;
  TasksDir d;
  hc::GeneratorConfig g;
  g.users = 1;
  g.takes_per_user = 2;  // the generator's least
  g.seed = 3;
  const hc::Take take = hc::generate_takes(g).value().front().front();
  ASSERT_TRUE(hc::write_take(take, d.dir));
  const std::string files = " --take '" + (d.dir / (take.name + ".csv")).string() + "' --labels '" +
                            (d.dir / (take.name + ".json")).string() + "'";
  auto r = d.tasks("author wave" + files + " --robots arm,cam");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("authored task 'wave' into " + d.db), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(std::to_string(take.labels.groups.size()) + " groups for 2 robots"), std::string::npos) << r.output;

  auto store = hc::TaskStore::open(d.db, "hrc/collaboration");
  ASSERT_TRUE(store) << store.error().message;
  const auto task = store->load("wave");
  ASSERT_TRUE(task) << task.error().message;
  EXPECT_EQ(task->clip.size(), take.clip.size());
  ASSERT_EQ(task->robots.size(), 2u);
  EXPECT_EQ(task->robots[0].robot(), "arm");
  EXPECT_EQ(task->robots[1].robot(), "cam");
  for (const auto& seq : task->robots) {
    ASSERT_EQ(seq.groups().size(), take.labels.groups.size()) << seq.robot();
    for (std::size_t k = 0; k < seq.groups().size(); ++k) {
      const auto& grp = seq.groups()[k];
      const auto& label = take.labels.groups[k];
      EXPECT_EQ(grp.name, label.name);
      EXPECT_EQ(grp.type, label.type);
      const double frame = 1.0 / task->clip.rate_hz;  // a group after an adjacent one starts a frame later
      EXPECT_NEAR(task->clip.frames[grp.begin].t, label.start, 2 * frame + 1e-9) << label.name;
      EXPECT_NEAR(task->clip.frames[grp.end - 1].t, label.end, frame + 1e-9) << label.name;
    }
  }

  // show numbers every group of the full sequence, and gives each authored one the step_index that
  // the authoring commands (record_example, clear_examples, ungroup) take.
  r = d.tasks("show wave");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto line_of = [&](const std::string& name) {  // the first line naming the group
    const auto at = r.output.find(" " + name + " ");
    return at == std::string::npos ? std::string() : r.output.substr(at, r.output.find('\n', at) - at);
  };
  for (std::size_t k = 0; k < take.labels.groups.size(); ++k)
    EXPECT_NE(line_of(take.labels.groups[k].name).find(", step_index " + std::to_string(k)), std::string::npos)
        << take.labels.groups[k].name << " in:\n" << r.output;
  ASSERT_NE(line_of("empty1"), "") << r.output;
  EXPECT_EQ(line_of("empty1").find("step_index"), std::string::npos) << "an Empty group has none:\n" << r.output;

  r = d.tasks("author wave" + files);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("task 'wave' already exists in " + d.db + " (--replace replaces it)"), std::string::npos) << r.output;
  r = d.tasks("author other" + files + " --robots arm,arm");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("robot 'arm' is named twice (--robots)"), std::string::npos) << r.output;
  r = d.tasks("author other --take '" + (d.dir / (take.name + ".csv")).string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("tasks author needs --take A.csv and --labels A.json"), std::string::npos) << r.output;
  std::ofstream(d.dir / "late.json") << R"({"groups":[{"name":"wave","type":"trigger","start":1.0,"end":999.0}]})";
  r = d.tasks("author other --take '" + (d.dir / (take.name + ".csv")).string() + "' --labels '" +
              (d.dir / "late.json").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("late.json"), std::string::npos) << "the error names the labels file\n" << r.output;
  r = d.tasks("list");
  EXPECT_NE(r.output.find("1 task in "), std::string::npos) << "nothing else was stored\n" << r.output;
  EXPECT_EQ(d.tasks("author wave" + files + " --replace").code, 0);
}

TEST(CollabCliTasksTest, ExportWritesOneRobotsGroupsAsATakeThatAuthorsTheSameTask) {
  // tasks export --take/--labels is the inverse of tasks author: the stored clip and one robot's
  // groups as a labelled take, which authors the same groups again (frame for frame) and which
  // 'hrc collab eval' and the mocap replay read.
  namespace hc = hrc::collaboration;
  TasksDir d;
  const hc::Take take = one_user_takes(5).front();
  ASSERT_TRUE(hc::write_take(take, d.dir));
  const std::string files = " --take '" + (d.dir / (take.name + ".csv")).string() + "' --labels '" +
                            (d.dir / (take.name + ".json")).string() + "'";
  ASSERT_EQ(d.tasks("author wave" + files + " --robots arm,cam").code, 0);

  const auto csv = d.dir / "out.csv", json = d.dir / "out.json";
  const std::string out = " --take '" + csv.string() + "' --labels '" + json.string() + "'";
  auto r = d.tasks("export wave" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("task 'wave' has robots arm, cam: say which with --robot"), std::string::npos) << r.output;
  r = d.tasks("export wave" + out + " --robot crane");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no robot named 'crane' (robots: arm, cam)"), std::string::npos) << r.output;
  r = d.tasks("export wave --take '" + csv.string() + "' --robot arm");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("tasks export needs both --take A.csv and --labels A.json"), std::string::npos) << r.output;
  r = d.tasks("export wave" + out + " --robot arm --out '" + (d.dir / "t.json").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(std::filesystem::exists(csv) || std::filesystem::exists(json)) << "a refused export writes nothing";

  r = d.tasks("export wave" + out + " --robot arm");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("exported task 'wave', robot arm: "), std::string::npos) << r.output;
  auto store = hc::TaskStore::open(d.db, "hrc/collaboration");
  ASSERT_TRUE(store) << store.error().message;
  const auto task = store->load("wave");
  ASSERT_TRUE(task) << task.error().message;
  const auto back = hc::read_take(csv, json);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->clip.size(), task->clip.size());
  for (std::size_t i = 0; i < task->clip.size(); i += 97) {
    EXPECT_NEAR(back->clip.frames[i].t, task->clip.frames[i].t, 1e-5) << i;
    EXPECT_LT((back->clip.frames[i].v - task->clip.frames[i].v).cwiseAbs().maxCoeff(), 1e-5) << i;
  }
  ASSERT_EQ(back->labels.groups.size(), take.labels.groups.size());
  for (std::size_t k = 0; k < take.labels.groups.size(); ++k) {
    EXPECT_EQ(back->labels.groups[k].name, take.labels.groups[k].name);
    EXPECT_EQ(back->labels.groups[k].type, take.labels.groups[k].type);
  }

  ASSERT_EQ(d.tasks("author again --take '" + csv.string() + "' --labels '" + json.string() + "' --robots arm").code, 0);
  const auto again = store->load("again");
  ASSERT_TRUE(again) << again.error().message;
  const auto& a = task->robots[0].groups();
  const auto& b = again->robots[0].groups();
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k].begin, a[k].begin) << a[k].name;
    EXPECT_EQ(b[k].end, a[k].end) << a[k].name;
  }
}

TEST(CollabCliTasksTest, EvalBackgroundAwaitsEachTriggerOfAStoredTaskOverARecording) {
  // eval-background on a stored task and a second take of the same user: each trigger group,
  // awaited over the whole recording, fires at its own gesture there (within 0.5 s of its
  // labelled end); the task authored from the take file gives the same report; errors name what is wrong.
  namespace hc = hrc::collaboration;
  TasksDir d;
  const auto takes = one_user_takes(5);
  ASSERT_TRUE(hc::write_take(takes[0], d.dir));
  ASSERT_TRUE(hc::write_take(takes[1], d.dir));
  const auto file = [&](const hc::Take& t, const char* ext) { return "'" + (d.dir / (t.name + ext)).string() + "'"; };
  ASSERT_EQ(d.tasks("author wave --take " + file(takes[0], ".csv") + " --labels " + file(takes[0], ".json") + " --robots arm").code, 0);

  const std::string background = " --background " + file(takes[1], ".csv");
  auto r = run_tool("eval-background --task wave --database '" + d.db + "'" + background + " --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto report = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(report["task"], "wave");
  EXPECT_EQ(report["robot"], "arm");
  std::size_t triggers = 0;
  for (const auto& lg : takes[1].labels.groups) {
    if (lg.type != hc::GroupType::Trigger) continue;
    ++triggers;
    const nlohmann::json* group = nullptr;
    for (const auto& j : report["groups"])
      if (j["name"] == lg.name) group = &j;
    ASSERT_NE(group, nullptr) << lg.name;
    bool at_its_gesture = false;
    for (double t : (*group)["firings_s"].get<std::vector<double>>()) at_its_gesture = at_its_gesture || std::abs(t - lg.end) < 0.5;
    EXPECT_TRUE(at_its_gesture) << lg.name << " (end " << lg.end << "): " << group->dump();
    EXPECT_LT((*group)["lowest_score"].get<double>(), 1.0) << lg.name;
  }
  EXPECT_EQ(report["groups"].size(), triggers);
  EXPECT_GE(report["firings"].get<std::size_t>(), triggers);

  r = run_tool("eval-background --author " + file(takes[0], ".csv") + " --author-labels " + file(takes[0], ".json") + background);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("background "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", robot robot\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  G1 (group "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" per min)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("; lowest score "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all " + std::to_string(triggers) + " trigger groups: " + report["firings"].dump() + " firings"),
            std::string::npos) << "the same firings as the stored task\n" << r.output;

  r = run_tool("eval-background --task wave --database '" + d.db + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing --background B.csv"), std::string::npos) << r.output;
  r = run_tool("eval-background --task wave --author " + file(takes[0], ".csv") + background);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("give either --task NAME or --author"), std::string::npos) << r.output;
  r = run_tool("eval-background --task wave --database '" + (d.dir / "nothing.db").string() + "'" + background);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no task store at "), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d.dir / "nothing.db")) << "a store is not created to be read";
  r = run_tool("eval-background --task wave --database '" + d.db + "' --robot crane" + background);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no robot named 'crane'"), std::string::npos) << r.output;
  r = run_tool("eval-background --task wave --database '" + d.db + "' --background " + file(takes[1], ".json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(takes[1].name + ".json:1: bad header"), std::string::npos) << r.output;
}

TEST(CollabCliTasksTest, ABadTaskFileIsRefusedNamingTheFileAndTheFieldAndChangesNothing) {
  TasksDir d;
  ASSERT_EQ(d.tasks("import '" + d.task_file.string() + "'").code, 0);
  auto j = nlohmann::json::parse(std::ifstream(d.task_file));
  j["robots"][0]["groups"][0]["examples"] = 5;
  const auto bad = d.dir / "bad.json";
  std::ofstream(bad) << j.dump();
  auto r = d.tasks("import '" + bad.string() + "' --replace");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(bad.string() + ": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".examples"), std::string::npos) << r.output;
  r = d.tasks("import '" + (d.dir / "missing.json").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("cannot read " + (d.dir / "missing.json").string()), std::string::npos) << r.output;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"frob", "unknown action 'frob'"},
           {"show", "tasks show needs one NAME"},
           {"copy", "tasks copy needs --to LOC"},
           {"list extra", "tasks list takes no name"}}) {
    r = d.tasks(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  }
  // The stored task is the one imported first.
  auto store = hrc::collaboration::TaskStore::open(d.db).value();
  EXPECT_EQ(store.load("assembly").value().robots[0].groups()[0].examples.size(), 0u);

  // A stored task that no longer parses is listed as such, still counts as existing, and can be removed.
  ASSERT_TRUE(hrc::collaboration::store::open_sqlite(d.db).value()->execute("UPDATE tasks SET json = '{' WHERE name = 'assembly'"));
  r = d.tasks("list");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("assembly: cannot be read: "), std::string::npos) << r.output;
  r = d.tasks("import '" + d.task_file.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;
  r = d.tasks("remove assembly");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(store.list().value().empty());
}

TEST(CollabCliTasksTest, CopyMovesTasksProgressAndStateFromSqliteToPostgres) {
  namespace hc = hrc::collaboration;
  TasksDir d;
  std::string why;
  auto pg = hc::testing::PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  ASSERT_EQ(d.tasks("import '" + d.task_file.string() + "'").code, 0);
  auto src = hc::TaskStore::open(d.db, "hrc/collaboration").value();  // the service's scope, the tool's default
  ASSERT_TRUE(src.save_group_progress("assembly", "arm", 3, 0.625));
  ASSERT_TRUE(src.set_meta("active_task", "assembly"));
  ASSERT_TRUE(src.set_meta("active_mode", "action"));

  auto r = d.tasks("copy --to '" + pg->uri() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("copied 1 task from " + d.db + " to " + pg->uri()), std::string::npos) << r.output;
  auto dst = hc::TaskStore::open(pg->uri(), "hrc/collaboration").value();
  const auto copied = dst.load("assembly").value();
  EXPECT_EQ(copied.current_group, (std::vector<std::size_t>{3, 0}));
  EXPECT_EQ(copied.current_progress[0], 0.625);
  EXPECT_EQ(dst.meta("active_task").value(), "assembly");
  EXPECT_EQ(dst.meta("active_mode").value(), "action");

  // Again: refused, nothing changes there; with --replace it goes through.
  ASSERT_TRUE(dst.save_progress("assembly", "arm", 4));
  r = d.tasks("copy --to '" + pg->uri() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("task 'assembly' already exists in " + pg->uri()), std::string::npos) << r.output;
  EXPECT_EQ(dst.load_progress("assembly", "arm").value(), 4u);
  r = d.tasks("copy assembly --replace --to '" + pg->uri() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(dst.load_progress("assembly", "arm").value(), 3u);
  r = d.tasks("copy nothere --to '" + pg->uri() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no task named 'nothere'"), std::string::npos) << r.output;

  // A store that cannot be reached: exit 1, the location without its password.
  r = run_tasks("list --database 'postgresql://hrc:s3cret@/hrc?host=/nonexistent-socket-dir'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("postgresql://hrc:***@/hrc"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("s3cret"), std::string::npos) << r.output;
}

TEST(CollabCliTasksTest, WhatARunningServiceActsIsNeitherRemovedNorReplacedNorOverwritten) {
  // This test process stands for a running service: it holds the instance's lock and its state
  // says it acts 'assembly'. On SQLite and on PostgreSQL.
  namespace hc = hrc::collaboration;
  TasksDir d;
  std::string why;
  auto pg = hc::testing::PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  const std::string running = "pid " + std::to_string(::getpid()) + " on host ";
  for (const std::string& location : {d.db, pg->uri()}) {
    SCOPED_TRACE(location);
    const auto tasks = [&](const std::string& args) { return run_tasks(args + " --database '" + location + "'"); };
    ASSERT_EQ(tasks("import '" + d.task_file.string() + "'").code, 0);
    auto store = hc::TaskStore::open(location, "hrc/collaboration").value();
    ASSERT_TRUE(store.save_progress("assembly", "arm", 2));
    ASSERT_TRUE(store.set_meta("active_task", "assembly"));
    ASSERT_TRUE(store.set_meta("active_mode", "action"));
    auto r = tasks("show assembly");
    EXPECT_NE(r.output.find("hrc/collaboration (this one): arm 2, 0.00 (not running)"), std::string::npos) << r.output;

    auto lock = hc::store::InstanceLock::acquire(location, "hrc/collaboration", {});
    ASSERT_TRUE(lock) << lock.error().message;
    r = tasks("show assembly");
    EXPECT_NE(r.output.find("hrc/collaboration (this one): arm 2, 0.00 (running: " + running), std::string::npos) << r.output;
    const std::string busy = "task 'assembly' is being acted by instance 'hrc/collaboration' (" + running;
    r = tasks("remove assembly");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(busy), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("stop it first (hrc collab cmd stop); nothing was removed"), std::string::npos) << r.output;
    r = tasks("import '" + d.task_file.string() + "' --replace");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("; nothing was imported"), std::string::npos) << r.output;
    EXPECT_EQ(store.list().value(), std::vector<std::string>{"assembly"});
    EXPECT_EQ(store.load_progress("assembly", "arm").value(), 2u) << "the running service's position is kept";

    // Copying into the store where it runs would overwrite its state.
    const std::string other = (d.dir / ("other_" + std::to_string(location.size()) + ".db")).string();
    ASSERT_EQ(run_tasks("import '" + d.task_file.string() + "' --database '" + other + "'").code, 0);
    r = run_tasks("copy --to '" + location + "' --replace --database '" + other + "'");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("instance 'hrc/collaboration' is running on "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("copying would overwrite its state: stop it first, nothing was copied"), std::string::npos)
        << r.output;
    EXPECT_EQ(store.load_progress("assembly", "arm").value(), 2u);

    // Running but not acting it: the task may be replaced. Stopped: removed.
    ASSERT_TRUE(store.set_meta("active_mode", "authoring"));
    r = tasks("import '" + d.task_file.string() + "' --replace");
    EXPECT_EQ(r.code, 0) << r.output;
    ASSERT_TRUE(store.set_meta("active_mode", "action"));
    lock->reset();
    // (On PostgreSQL the server ends the released session a moment later.)
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
         (r = tasks("remove assembly")).code != 0 && std::chrono::steady_clock::now() < until;) {
    }
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(store.list().value().empty());
  }
}

