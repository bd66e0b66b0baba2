#include <gtest/gtest.h>

#include <fstream>

#include "hrc/launch/deployment.hpp"

using namespace hrc::launch;
using namespace std::chrono_literals;

namespace {

const char* kFull = R"(
name: default-cell
dds: cyclonedds
domain_id: 7
namespace: hrc
profile: localhost
services:
  - name: mocap
    executable: hrc-mocap
    args: ["--rate", 90]
    config: services/mocap/config/default.yaml
    dds: fastdds
    namespace: lab
    restart: always
    max_restarts: 3
    period_s: 30
    backoff_initial_ms: 100
    backoff_max_ms: 800
    env: {KEY: value, OTHER: 2}
    image: localhost/hrc-runtime:latest
    volumes: ["models:/models:ro"]
  - name: planner
    executable: /usr/bin/hrc-planner
)";

/// Minimal valid document with `extra` appended to the single service.
std::string with_service(const std::string& extra) {
  return "name: cell\nservices:\n  - name: a\n    executable: a\n" + extra;
}

/// Parses `yaml` expecting failure; returns the message.
std::string error_of(const std::string& yaml) {
  auto r = parse_deployment(yaml, "cell.yaml");
  EXPECT_FALSE(r) << "unexpectedly valid:\n" << yaml;
  return r ? std::string{} : r.error().message;
}

TEST(Deployment, ParsesEveryField) {
  auto r = parse_deployment(kFull, "cell.yaml");
  ASSERT_TRUE(r) << r.error().message;
  const auto& d = *r;
  EXPECT_EQ(d.name, "default-cell");
  EXPECT_EQ(d.dds, DdsVendor::CycloneDds);
  EXPECT_EQ(d.domain_id, 7);
  ASSERT_EQ(d.services.size(), 2U);
  const auto& m = d.services[0];
  EXPECT_EQ(m.args, (std::vector<std::string>{"--rate", "90"}));
  EXPECT_EQ(m.config, "services/mocap/config/default.yaml");
  EXPECT_EQ(d.vendor_of(m), DdsVendor::FastDds);
  EXPECT_EQ(d.namespace_of(m), "lab");
  EXPECT_EQ(m.restart.mode, RestartMode::Always);
  EXPECT_EQ(m.restart.max_restarts, 3);
  EXPECT_EQ(m.restart.period, 30'000ms);
  EXPECT_EQ(m.restart.backoff_initial, 100ms);
  EXPECT_EQ(m.restart.backoff_max, 800ms);
  EXPECT_EQ(m.env.at("OTHER"), "2");
  EXPECT_EQ(m.image, "localhost/hrc-runtime:latest");
  EXPECT_EQ(m.volumes, (std::vector<std::string>{"models:/models:ro"}));
  EXPECT_FALSE(d.services[1].image);
}

TEST(Deployment, AppliesDefaults) {
  auto r = parse_deployment(with_service(""), "cell.yaml");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->dds, DdsVendor::CycloneDds);
  EXPECT_EQ(r->domain_id, 0);
  EXPECT_EQ(r->ns, "hrc");
  EXPECT_EQ(r->profile, "localhost");
  const auto& s = r->services[0];
  EXPECT_EQ(s.restart.mode, RestartMode::OnFailure);
  EXPECT_EQ(s.restart.max_restarts, 5);
  EXPECT_EQ(s.restart.period, 60'000ms);
  EXPECT_EQ(s.restart.backoff_initial, 200ms);
  EXPECT_EQ(s.restart.backoff_max, 5000ms);
  EXPECT_FALSE(s.config);
  EXPECT_EQ(r->vendor_of(s), DdsVendor::CycloneDds);
}

/// A broken document and the fragments its error must contain (file, field path, allowed values).
struct BadCase {
  const char* label;
  std::string yaml;
  std::vector<std::string> expected;
};

class DeploymentErrors : public testing::TestWithParam<BadCase> {};

TEST_P(DeploymentErrors, NameFileFieldAndAllowedValues) {
  auto msg = error_of(GetParam().yaml);
  EXPECT_NE(msg.find("cell.yaml"), std::string::npos) << msg;
  for (const auto& e : GetParam().expected) EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
}

const std::string kTwo = "name: cell\nservices:\n  - {name: a, executable: a}\n  - {name: b, executable: b}\n";

INSTANTIATE_TEST_SUITE_P(
    Validation, DeploymentErrors,
    testing::Values(
        BadCase{"not_a_mapping", "- 1\n- 2\n", {"<root>", "expected a mapping"}},
        BadCase{"invalid_yaml", "name: [unclosed\n", {"invalid YAML"}},
        BadCase{"missing_name", "services:\n  - {name: a, executable: a}\n", {"name: required field is missing", "[a-z0-9_-]+"}},
        BadCase{"bad_name", "name: Bad Cell\nservices:\n  - {name: a, executable: a}\n", {"name: 'Bad Cell'", "[a-z0-9_-]+"}},
        BadCase{"unknown_top_key", "name: c\nservice: []\nservices:\n  - {name: a, executable: a}\n", {"service: unknown key", "allowed: "}},
        BadCase{"bad_dds", "name: c\ndds: opendds\nservices:\n  - {name: a, executable: a}\n", {"dds: 'opendds'", "fastdds | cyclonedds"}},
        BadCase{"domain_too_big", "name: c\ndomain_id: 233\nservices:\n  - {name: a, executable: a}\n", {"domain_id: '233'", "0..232"}},
        BadCase{"domain_negative", "name: c\ndomain_id: -1\nservices:\n  - {name: a, executable: a}\n", {"domain_id", "0..232"}},
        BadCase{"domain_not_int", "name: c\ndomain_id: zero\nservices:\n  - {name: a, executable: a}\n", {"domain_id: 'zero'", "integer in 0..232"}},
        BadCase{"bad_namespace", "name: c\nnamespace: 'a b'\nservices:\n  - {name: a, executable: a}\n", {"namespace: 'a b'", "[A-Za-z0-9_/]+"}},
        BadCase{"bad_profile", "name: c\nprofile: 'LAN!'\nservices:\n  - {name: a, executable: a}\n", {"profile: 'LAN!'", "localhost, lan, multihost"}},
        BadCase{"no_services", "name: c\n", {"services: expected a non-empty sequence"}},
        BadCase{"empty_services", "name: c\nservices: []\n", {"services: expected a non-empty sequence"}},
        BadCase{"service_not_map", "name: c\nservices:\n  - mocap\n", {"services[0]: expected a mapping"}},
        BadCase{"missing_executable", "name: c\nservices:\n  - {name: a}\n", {"services[0].executable: required field is missing"}},
        BadCase{"bad_service_name", "name: c\nservices:\n  - {name: A!, executable: a}\n", {"services[0].name: 'A!'", "[a-z0-9_-]+"}},
        BadCase{"duplicate_name", kTwo + "  - {name: a, executable: c}\n", {"services[2].name: 'a' is not unique"}},
        BadCase{"typo_key", with_service("    restrat: always\n"), {"services[0].restrat: unknown key", "restart"}},
        BadCase{"bad_restart", kTwo + "  - {name: c, executable: c, restart: sometimes}\n", {"services[2].restart: 'sometimes'", "never | on-failure | always"}},
        BadCase{"bad_max_restarts", with_service("    max_restarts: 1001\n"), {"services[0].max_restarts: '1001'", "0..1000"}},
        BadCase{"bad_period", with_service("    period_s: 0\n"), {"services[0].period_s: '0'", "> 0", "<= 86400"}},
        BadCase{"bad_backoff_initial", with_service("    backoff_initial_ms: -5\n"), {"services[0].backoff_initial_ms", "0..3600000"}},
        BadCase{"backoff_max_below_initial", with_service("    backoff_initial_ms: 500\n    backoff_max_ms: 100\n"), {"services[0].backoff_max_ms: 100 is below backoff_initial_ms 500"}},
        BadCase{"bad_service_dds", with_service("    dds: zenoh\n"), {"services[0].dds: 'zenoh'", "fastdds | cyclonedds"}},
        BadCase{"args_not_list", with_service("    args: --rate 90\n"), {"services[0].args: expected a sequence"}},
        BadCase{"args_item_not_scalar", with_service("    args: [[1]]\n"), {"services[0].args[0]: expected a string"}},
        BadCase{"env_not_map", with_service("    env: [A]\n"), {"services[0].env: expected a mapping"}},
        BadCase{"volumes_not_list", with_service("    volumes: models:/models\n"), {"services[0].volumes: expected a sequence"}},
        BadCase{"volume_relative_target", with_service("    volumes: [\"models:models\"]\n"), {"services[0].volumes[0]: 'models:models'", "absolute"}},
        BadCase{"volume_bad_mode", with_service("    volumes: [\"m:/m:xx\"]\n"), {"services[0].volumes[0]: 'm:/m:xx'", "ro|rw"}},
        BadCase{"env_bad_name", with_service("    env: {1X: v}\n"), {"services[0].env.1X", "[A-Za-z_][A-Za-z0-9_]*"}},
        BadCase{"env_reserved", with_service("    env: {HRC_DDS: fastdds}\n"), {"services[0].env.HRC_DDS: reserved"}},
        BadCase{"empty_config", with_service("    config: ''\n"), {"services[0].config", "a file path"}}),
    [](const testing::TestParamInfo<BadCase>& p) { return p.param.label; });

TEST(Deployment, ReportsEveryErrorWithLineNumbers) {
  auto msg = error_of("name: c\ndomain_id: 999\nservices:\n  - {name: a, executable: a, restart: maybe}\n");
  EXPECT_NE(msg.find("cell.yaml:2: domain_id"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cell.yaml:4: services[0].restart"), std::string::npos) << msg;
}

TEST(Deployment, LoadReportsUnreadableFile) {
  auto r = load_deployment("/nonexistent/cell.yaml");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("/nonexistent/cell.yaml"), std::string::npos);
}

TEST(Deployment, LoadsFromFile) {
  auto file = std::filesystem::temp_directory_path() / "hrc_test_launch_deployment.yaml";
  std::ofstream(file) << kFull;
  auto r = load_deployment(file);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->source, file.string());
  std::filesystem::remove(file);
}

}  // namespace
