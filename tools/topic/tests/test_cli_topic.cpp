// hrc-topic against live DDS: discovery of Fast DDS and Cyclone DDS endpoints, echo and pub as child
// processes. Every wait is a deadline on a condition.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>

#include "child_process.hpp"
#include "cli_support.hpp"
#include "hrc/comm/discovery.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/comm/wait.hpp"
#include "hrc_idl/all_json.hpp"
#include "hrc_idl/robot.hpp"
#include "type_registry.hpp"

using namespace std::chrono_literals;
using hrc::cli::testing::Child;
using hrc_robot::msg::JointState;
namespace comm = hrc::comm;

namespace {

struct CliTopicTest : testing::Test {
  static void SetUpTestSuite() { hrc::cli::testing::use_unique_domain(); }

  static std::shared_ptr<comm::Participant> participant(comm::Vendor vendor) {
    auto cfg = comm::config_from_environment().value();
    cfg.vendor = vendor;
    cfg.name = "test_cli_topic";
    return comm::Participant::create(cfg).value();
  }

  static JointState sample(std::int32_t id) {
    JointState js;
    js.robot_id = id;
    js.header.frame_id = "base_link";
    js.name = {"j1", "j2"};
    js.position = {0.5, -0.0};
    js.velocity = {1e-300, std::numeric_limits<double>::max()};
    return js;
  }
};

TEST_F(CliTopicTest, DiscoveryFindsFastDdsAndCycloneWriters) {
  auto fast = participant(comm::Vendor::FastDds);
  auto cyc = participant(comm::Vendor::CycloneDds);
  auto pf = fast->create_publisher<JointState>("cli_test/from_fast", comm::qos::state_latched()).value();
  auto pc = cyc->create_publisher<JointState>("cli_test/from_cyclone", comm::qos::sensor_stream()).value();
  auto sf = fast->create_subscriber<JointState>("cli_test/from_cyclone", comm::qos::sensor_stream()).value();
  auto has = [](const std::vector<comm::TopicInfo>& ts, const std::string& name, int writers, int readers) {
    for (const auto& t : ts) {
      if (t.name == name && t.type_name == comm::TypeSupport<JointState>::dds_type_name && t.writers >= writers &&
          t.readers >= readers)
        return true;
    }
    return false;
  };
  auto topics = comm::discover_topics(comm::config_from_environment().value(), 10s, [&](const auto& ts) {
    return has(ts, "rt/hrc/cli_test/from_fast", 1, 0) && has(ts, "rt/hrc/cli_test/from_cyclone", 1, 1);
  });
  ASSERT_TRUE(topics) << topics.error().message;
  EXPECT_TRUE(has(*topics, "rt/hrc/cli_test/from_fast", 1, 0));
  EXPECT_TRUE(has(*topics, "rt/hrc/cli_test/from_cyclone", 1, 1));
}

TEST_F(CliTopicTest, ListAsProcessShowsTopic) {
  auto cyc = participant(comm::Vendor::CycloneDds);
  auto pub = cyc->create_publisher<JointState>("cli_test/listed", comm::qos::event()).value();
  Child list({HRC_TOPIC_EXE, "list", "--json", "--timeout-ms", "3000"});
  ASSERT_TRUE(list.started());
  auto line = list.read_line(15s);
  ASSERT_TRUE(line);
  EXPECT_EQ(list.wait(5s), 0);
  const auto j = nlohmann::json::parse(*line);
  bool found = false;
  for (const auto& t : j) {
    found = found || (t["name"] == "rt/hrc/cli_test/listed" && t["writers"].get<int>() >= 1 &&
                      t["type"] == "hrc_robot::msg::dds_::JointState_");
  }
  EXPECT_TRUE(found) << *line;
}

TEST_F(CliTopicTest, EchoPrintsSampleOfFastDdsWriterFoundByDiscovery) {
  auto fast = participant(comm::Vendor::FastDds);
  auto pub = fast->create_publisher<JointState>("cli_test/echo", comm::qos::sensor_stream()).value();
  const JointState js = sample(7);
  // No --type: echo finds it by discovery. Full DDS name form of the topic.
  Child echo({HRC_TOPIC_EXE, "echo", "rt/hrc/cli_test/echo", "--count", "1", "--timeout-ms", "20000"});
  ASSERT_TRUE(echo.started());
  std::atomic<bool> stop{false};
  std::thread writer([&] {  // best effort, volatile: keep publishing until the child has it
    while (!stop) {
      (void)pub.publish(js);
      std::this_thread::sleep_for(20ms);
    }
  });
  auto line = echo.read_line(25s);
  stop = true;
  writer.join();
  ASSERT_TRUE(line);
  EXPECT_EQ(echo.wait(5s), 0);
  JointState back;
  ASSERT_EQ(from_json_value(nlohmann::json::parse(*line), back), std::nullopt) << *line;
  EXPECT_EQ(back, js);
  EXPECT_EQ(comm::to_cdr(back), comm::to_cdr(js));  // -0.0 and extreme doubles bit-exact
}

// The cell's layout: a Fast DDS writer (mocap) and a Cyclone DDS reader of the same topic (collaboration),
// each its own process, already run when a Cyclone echo starts. The echo learns the type from the Cyclone
// reader within ms, before the Fast participant's endpoints arrive. With discovery on a second Cyclone
// participant of the echo's process, 5 of 8 such echoes never received a sample (Cyclone 0.10; see
// comm::discover_topics and docs/dds-interop.md); with discovery on the echo's participant, none failed.
TEST_F(CliTopicTest, CycloneEchoReceivesFastWriterWhenTypeIsFoundThroughAnotherReader) {
  const std::string type = "hrc_robot::msg::JointState";
  ::setenv("HRC_DDS", "fastdds", 1);
  Child writer({HRC_TOPIC_EXE, "pub", "cli_test/mixed", "--type", type, "--json", R"({"robot_id":3})", "--rate", "90",
                "--count", "0"});
  ::setenv("HRC_DDS", "cyclonedds", 1);
  Child other_reader({HRC_TOPIC_EXE, "echo", "cli_test/mixed", "--type", type, "--timeout-ms", "0"});
  ASSERT_TRUE(writer.started() && other_reader.started());
  ASSERT_TRUE(other_reader.read_line(15s)) << "the Cyclone reader never received the Fast writer";
  int ok = 0;
  constexpr int kEchoes = 8;
  for (int i = 0; i < kEchoes; ++i) {
    Child echo({HRC_TOPIC_EXE, "echo", "cli_test/mixed", "--count", "1", "--timeout-ms", "4000"});
    if (!echo.started()) break;
    auto line = echo.read_line(8s);
    ok += (line && echo.wait(5s) == 0) ? 1 : 0;
  }
  ::unsetenv("HRC_DDS");
  EXPECT_EQ(ok, kEchoes);
}

// Two transient-local readers of one Fast DDS writer in one Cyclone participant, the second created after
// the first has the writer's sample: the second must get the history too (the late-joiner rule across
// vendors, inside one process). The writer publishes every 5 s, so only the history can arrive in time.
TEST_F(CliTopicTest, SecondLatchedCycloneReaderInOneProcessGetsFastWritersHistory) {
  ::setenv("HRC_DDS", "fastdds", 1);
  Child writer({HRC_TOPIC_EXE, "pub", "cli_test/latched", "--type", "hrc_robot::msg::JointState", "--json",
                R"({"robot_id":9})", "--qos", "state", "--rate", "0.2", "--count", "0"});
  ::unsetenv("HRC_DDS");
  ASSERT_TRUE(writer.started());
  auto cyc = participant(comm::Vendor::CycloneDds);
  std::atomic<int> first{0}, second{0};
  auto a = cyc->create_subscriber<JointState>("cli_test/latched", comm::qos::state_latched(),
                                              [&](const JointState& m, const comm::SampleInfo&) {
                                                if (m.robot_id == 9) ++first;
                                              })
               .value();
  ASSERT_TRUE(comm::wait_until([&] { return first.load() > 0; }, 15s));
  const auto t0 = std::chrono::steady_clock::now();
  auto b = cyc->create_subscriber<JointState>("cli_test/latched", comm::qos::state_latched(),
                                              [&](const JointState& m, const comm::SampleInfo&) {
                                                if (m.robot_id == 9) ++second;
                                              })
               .value();
  EXPECT_TRUE(comm::wait_until([&] { return second.load() > 0; }, 2500ms))
      << "the second reader got nothing from the history within 2.5 s";
  std::printf("second latched reader: %lld ms\n",
              static_cast<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                         std::chrono::steady_clock::now() - t0)
                                         .count()));
}

TEST_F(CliTopicTest, PubDeliversParsedSample) {
  auto cyc = participant(comm::Vendor::CycloneDds);
  std::mutex m;
  std::optional<JointState> got;
  auto sub = cyc->create_subscriber<JointState>("cli_test/pub", comm::qos::event(),
                                               [&](const JointState& v, const comm::SampleInfo&) {
                                                 std::lock_guard<std::mutex> lock(m);
                                                 got = v;
                                               })
                 .value();
  const JointState js = sample(3);
  const std::string text = hrc::cli::json_line(to_json_value(js));
  Child pub({HRC_TOPIC_EXE, "pub", "cli_test/pub", "--type", "hrc_robot::msg::JointState", "--json", text,
             "--count", "1", "--wait-ms", "10000"});
  ASSERT_TRUE(pub.started());
  EXPECT_EQ(pub.wait(20s), 0);
  ASSERT_TRUE(comm::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return got.has_value();
      },
      5s));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(*got, js);
}

TEST_F(CliTopicTest, PubRejectsBadFieldWithPathAndUsageErrors) {
  Child bad({HRC_TOPIC_EXE, "pub", "x", "--type", "hrc_robot::msg::JointState", "--json",
             R"({"position":[1,"a"]})", "--wait-ms", "0"},
            true);
  const std::string out = bad.read_all(15s);
  EXPECT_EQ(bad.wait(5s), 1);
  EXPECT_NE(out.find("position[1]: expected double"), std::string::npos) << out;

  Child not_json({HRC_TOPIC_EXE, "pub", "x", "--type", "hrc_robot::msg::JointState", "--json", "{", "--wait-ms", "0"}, true);
  EXPECT_NE(not_json.read_all(15s).find("not valid JSON"), std::string::npos);
  EXPECT_EQ(not_json.wait(5s), 1);

  Child usage({HRC_TOPIC_EXE, "echo"}, true);
  usage.read_all(5s);
  EXPECT_EQ(usage.wait(5s), 2);
  Child unknown_type({HRC_TOPIC_EXE, "echo", "x", "--type", "nope::msg::X"}, true);
  unknown_type.read_all(5s);
  EXPECT_EQ(unknown_type.wait(5s), 2);
  Child help({HRC_TOPIC_EXE, "pub", "--help"});
  EXPECT_NE(help.read_all(5s).find("usage: hrc-topic pub"), std::string::npos);
  EXPECT_EQ(help.wait(5s), 0);
}

TEST(CliTopicNames, RosAndFullForms) {
  EXPECT_EQ(hrc::cli::topic_argument("rt/hrc/robot/joint_states"), "/hrc/robot/joint_states");
  EXPECT_EQ(hrc::cli::topic_argument("robot/joint_states"), "robot/joint_states");
  EXPECT_EQ(hrc::cli::dds_topic_name("robot/joint_states", "cell1"), "rt/cell1/robot/joint_states");
  EXPECT_EQ(hrc::cli::dds_topic_name("/x", "cell1"), "rt/x");
  EXPECT_EQ(hrc::cli::dds_topic_name("rt/a/b", "cell1"), "rt/a/b");
  ASSERT_NE(hrc::cli::find_topic_type("hrc_robot::msg::dds_::JointState_"), nullptr);
  EXPECT_EQ(hrc::cli::find_topic_type("hrc_robot/msg/JointState"), hrc::cli::find_topic_type("::hrc_robot::msg::JointState"));
  EXPECT_EQ(hrc::cli::find_topic_type("hrc_robot::msg::Nope"), nullptr);
}

}  // namespace
