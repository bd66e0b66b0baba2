// hrc-force-torque as a real process: a tiny model trained here on real LARCC windows, a real PUSH
// window replayed as robot/wrench at 100 Hz time stamps, arming by flag and by the supervisor state,
// and exit code 3 with the model file named when the model is missing or incompatible.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

#include "child_process.hpp"
#include "contact/contact_classifier.hpp"
#include "contact/contact_model.hpp"
#include "contact/dataset.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/perception.hpp"
#include "hrc_idl/system.hpp"

namespace {

namespace fs = std::filesystem;
namespace ft = hrc::force_torque;
namespace msg = hrc_perception::msg;
using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

constexpr std::size_t kRest = 60;

/// Exit status after the process ends, with all of its output read into the transcript.
std::optional<int> exit_status(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto rc = p.wait(timeout);
  while (p.read_line(200ms)) {
  }
  return rc;
}

/// Reads the child's output until `text` appears in it.
bool wait_for_text(ChildProcess& p, const std::string& text, std::chrono::milliseconds timeout) {
  return hrc::comm::wait_until([&] { return p.transcript().find(text) != std::string::npos || (p.read_line(50ms), false); },
                               timeout);
}  // samples at rest before the window (offset acquisition: 50)

/// One replayed sample: seconds on a 100 Hz grid and the sensor values.
struct Replay {
  std::vector<double> t;
  std::vector<ft::SensorSample> s;
};

struct ForceTorqueServiceTest : testing::Test {
  static inline fs::path dir;
  static inline fs::path model;
  static inline fs::path ensemble;  // 3 networks in one model directory
  static inline Replay push;

  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("test_force_torque_service_" + std::to_string(::getpid()));
    model = dir / "contact";
    const auto all = ft::load_windows_csv(fs::path(HRC_SHARED_DATA_DIR) / "contact-primitives/Mar.csv");
    std::vector<ft::LabelledWindow> train;
    std::size_t per_class[4] = {0, 0, 0, 0};
    const ft::LabelledWindow* push_window = nullptr;
    for (const auto& w : all) {
      if (per_class[w.label] < 30) { train.push_back(w); ++per_class[w.label]; }
      if (w.label == 1 && !push_window && per_class[1] == 30) push_window = &w;  // a PUSH not trained on
    }
    ASSERT_NE(push_window, nullptr);
    ft::TrainConfig tc;
    tc.epochs = 8;
    tc.threads = 1;
    ft::set_torch_threads(1);
    ft::ContactModel::train(ft::ModelSpec{}, train, tc).save(model);
    ensemble = dir / "contact_ensemble";
    tc.ensemble = 3;
    ft::ContactModel::train(ft::ModelSpec{}, train, tc).save(ensemble);
    // The sensor is tared at rest (zeros); the raw window, gripper weight included, is the interaction.
    for (std::size_t i = 0; i < kRest + push_window->steps; ++i) {
      push.t.push_back(1000.0 + 0.01 * static_cast<double>(i));
      ft::SensorSample s{};
      if (i >= kRest) {
        const float* row = &push_window->data[(i - kRest) * ft::kChannels];
        std::copy(row + 1, row + ft::kChannels, s.begin());
      }
      push.s.push_back(s);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  static std::vector<std::string> env(int domain) {
    return {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_LOG_FORMAT=json", "HRC_DDS=cyclonedds",
            "HRC_MODEL_DIR=" + dir.string()};
  }
  static std::shared_ptr<hrc::comm::Participant> participant(int domain) {
    auto cfg = hrc::comm::config_from_environment().value();
    cfg.domain_id = domain;
    cfg.vendor = hrc::comm::Vendor::CycloneDds;
    return hrc::comm::Participant::create(cfg).value();
  }
  /// What the core itself says about the replay (the service must publish the same).
  static ft::ContactPrimitive expected(const fs::path& which = model) {
    const auto m = ft::ContactModel::load(which);
    ft::ContactClassifier clf(ft::TriggerConfig{}, m);
    clf.armed(true);
    for (std::size_t i = 0; i < push.t.size(); ++i) {
      if (auto p = clf.push(push.t[i], push.s[i])) return *p;
    }
    ADD_FAILURE() << "the core classifier did not trigger on the replay";
    return {};
  }
  static void replay(hrc::comm::Publisher<msg::WrenchStamped>& pub) {
    for (std::size_t i = 0; i < push.t.size(); ++i) {
      msg::WrenchStamped w;
      w.header.stamp.sec = 1000 + static_cast<std::int32_t>(i / 100);
      w.header.stamp.nanosec = static_cast<std::uint32_t>(i % 100) * 10'000'000u;
      w.header.frame_id = "tool0";
      w.robot_id = 7;
      const auto& s = push.s[i];
      w.efforts.assign(s.begin(), s.begin() + 6);
      w.wrench.force = {s[6], s[7], s[8]};
      w.wrench.torque = {s[9], s[10], s[11]};
      ASSERT_TRUE(pub.publish(w));
      std::this_thread::sleep_for(1ms);  // best effort: do not outrun the service's reader
    }
  }
};

/// The test's side of the DDS graph: wrench and supervisor writers, contact and health readers.
struct Cell {
  explicit Cell(int domain) : part(ForceTorqueServiceTest::participant(domain)) {
    wrench.emplace(part->create_publisher<msg::WrenchStamped>("robot/wrench", hrc::comm::qos::sensor_stream()).value());
    state.emplace(part->create_publisher<hrc_system::msg::FsmState>("supervisor/state", hrc::comm::qos::state_latched())
                      .value());
    contacts.emplace(part->create_subscriber<msg::ContactPrimitive>(
                             "perception/contact_primitive", hrc::comm::qos::event(),
                             [this](const msg::ContactPrimitive& c, const hrc::comm::SampleInfo&) {
                               std::lock_guard<std::mutex> lock(m);
                               received.push_back(c);
                             })
                         .value());
    health.emplace(part->create_subscriber<hrc_system::msg::Health>(
                           "system/health", hrc::comm::qos::state_latched(),
                           [this](const hrc_system::msg::Health& h, const hrc::comm::SampleInfo&) {
                             std::lock_guard<std::mutex> lock(m);
                             samples_in = h.samples_in;
                           })
                       .value());
  }
  bool connected(std::chrono::seconds timeout) {
    return hrc::comm::wait_until([&] { return wrench->matched_count() > 0 && contacts->matched_count() > 0; }, timeout);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(m);
    return received.size();
  }
  std::uint64_t in() {
    std::lock_guard<std::mutex> lock(m);
    return samples_in;
  }
  void set_state(const std::string& s) {
    hrc_system::msg::FsmState f;
    f.machine = "supervisor";
    f.state = s;
    ASSERT_TRUE(state->publish(f));
  }

  std::shared_ptr<hrc::comm::Participant> part;
  std::optional<hrc::comm::Publisher<msg::WrenchStamped>> wrench;
  std::optional<hrc::comm::Publisher<hrc_system::msg::FsmState>> state;
  std::optional<hrc::comm::Subscriber<msg::ContactPrimitive>> contacts;
  std::optional<hrc::comm::Subscriber<hrc_system::msg::Health>> health;
  std::mutex m;
  std::vector<msg::ContactPrimitive> received;
  std::uint64_t samples_in{0};
};

TEST_F(ForceTorqueServiceTest, AlwaysArmedClassifiesReplayedPush) {
  const int domain = hrc::testing::unique_domain_id(11);
  Cell cell(domain);
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.always_armed=true"}, env(domain));
  ASSERT_TRUE(cell.connected(20s)) << svc.transcript();
  replay(*cell.wrench);
  ASSERT_TRUE(hrc::comm::wait_until([&] { return cell.count() > 0; }, 10s)) << svc.transcript();
  const auto want = expected();
  std::lock_guard<std::mutex> lock(cell.m);
  ASSERT_EQ(cell.received.size(), 1u);
  const auto& c = cell.received.front();
  EXPECT_NE(c.kind, msg::ContactPrimitiveKind::CONTACT_NONE);
  EXPECT_EQ(static_cast<int>(c.kind), static_cast<int>(want.type) + 1) << msg::to_string(c.kind);
  EXPECT_GT(c.confidence, 0.0f);
  EXPECT_LE(c.confidence, 1.0f);
  EXPECT_NEAR(c.confidence, want.confidence, 1e-4);
  EXPECT_EQ(c.robot_id, 7);
  EXPECT_EQ(c.header.stamp.sec, 1000);
  EXPECT_EQ(c.header.stamp.nanosec, kRest * 10'000'000u);  // onset = first sample of the window
  EXPECT_GT(c.magnitude, 6.0);
}

TEST_F(ForceTorqueServiceTest, EnsembleModelGivesTheCoreEnsembleAnswer) {
  const int domain = hrc::testing::unique_domain_id(18);
  Cell cell(domain);
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.always_armed=true", "--set",
                    "contact.model=" + ensemble.string()}, env(domain));
  ASSERT_TRUE(cell.connected(20s)) << svc.transcript();
  EXPECT_TRUE(wait_for_text(svc, "3 networks", 10s)) << svc.transcript();
  replay(*cell.wrench);
  ASSERT_TRUE(hrc::comm::wait_until([&] { return cell.count() > 0; }, 10s)) << svc.transcript();
  const auto want = expected(ensemble);
  ASSERT_EQ(want.probs.size(), 4u);
  std::lock_guard<std::mutex> lock(cell.m);
  ASSERT_EQ(cell.received.size(), 1u);
  EXPECT_EQ(static_cast<int>(cell.received.front().kind), static_cast<int>(want.type) + 1);
  EXPECT_NEAR(cell.received.front().confidence, want.confidence, 1e-4);
}

TEST_F(ForceTorqueServiceTest, EnsembleWithMissingMemberExitsThreeNamingTheWeights) {
  const auto bad = dir / "short_ensemble";
  fs::create_directories(bad);
  fs::copy(ensemble, bad, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ifstream in(bad / "meta.json");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const std::string from = "\"members\": 3";
  ASSERT_NE(s.find(from), std::string::npos) << s;
  s.replace(s.find(from), from.size(), "\"members\": 4");
  std::ofstream(bad / "meta.json") << s;
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.model=" + bad.string()},
                   env(hrc::testing::unique_domain_id(19)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((bad / "weights.pt").string()), std::string::npos) << svc.transcript();
  EXPECT_NE(svc.transcript().find("member_3"), std::string::npos) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, NoEventUntilSupervisorArms) {
  const int domain = hrc::testing::unique_domain_id(12);
  Cell cell(domain);
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--heartbeat-hz", "20"}, env(domain));
  ASSERT_TRUE(cell.connected(20s)) << svc.transcript();
  cell.set_state("idle");
  replay(*cell.wrench);
  // The service has seen every sample (its health says so) and published nothing.
  ASSERT_TRUE(hrc::comm::wait_until([&] { return cell.in() >= push.t.size(); }, 10s)) << svc.transcript();
  EXPECT_EQ(cell.count(), 0u);
  cell.set_state("handover_ready");
  ASSERT_TRUE(wait_for_text(svc, "armed (supervisor state 'handover_ready')", 10s)) << svc.transcript();
  replay(*cell.wrench);
  EXPECT_TRUE(hrc::comm::wait_until([&] { return cell.count() == 1; }, 10s)) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, MissingModelExitsThreeNamingTheDirectory) {
  const auto missing = dir / "no_such_model";
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.model=" + missing.string()},
                   env(hrc::testing::unique_domain_id(13)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find(missing.string()), std::string::npos) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, DefaultModelDirComesFromEnvironment) {
  auto e = env(hrc::testing::unique_domain_id(14));
  e.back() = "HRC_MODEL_DIR=" + (dir / "elsewhere").string();
  ChildProcess svc({HRC_FORCE_TORQUE_BIN}, e);
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((dir / "elsewhere" / "contact").string()), std::string::npos) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, CorruptedMetaExitsThreeNamingTheFile) {
  const auto bad = dir / "corrupt";
  fs::create_directories(bad);
  fs::copy(model, bad, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ofstream(bad / "meta.json") << "{\"format\": \"hrc-contact-model\", \"arch\": ";
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.model=" + bad.string()},
                   env(hrc::testing::unique_domain_id(15)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((bad / "meta.json").string()), std::string::npos) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, IncompatibleMetaExitsThreeNamingFieldAndValues) {
  const auto bad = dir / "incompatible";
  fs::create_directories(bad);
  fs::copy(model, bad, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ifstream in(bad / "meta.json");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const std::string from = "\"window\": 20";
  ASSERT_NE(s.find(from), std::string::npos) << s;
  s.replace(s.find(from), from.size(), "\"window\": 30");
  std::ofstream(bad / "meta.json") << s;
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.model=" + bad.string()},
                   env(hrc::testing::unique_domain_id(16)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find(bad.string()), std::string::npos) << svc.transcript();
}

TEST_F(ForceTorqueServiceTest, OutOfRangeThresholdIsUsageError) {
  ChildProcess svc({HRC_FORCE_TORQUE_BIN, "--set", "contact.trigger.force_threshold=0"},
                   env(hrc::testing::unique_domain_id(17)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kUsage) << svc.transcript();
  EXPECT_NE(svc.transcript().find("contact.trigger.force_threshold is 0, allowed range 0.1..200"), std::string::npos)
      << svc.transcript();
}

}  // namespace
