#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <unistd.h>

#include "hrc/launch/exit_codes.hpp"
#include "hrc/launch/plan.hpp"
#include "hrc/launch/state_file.hpp"

using namespace hrc::launch;
namespace fs = std::filesystem;

namespace {

struct PlanTest : testing::Test {
  Deployment deployment = *parse_deployment(R"(
name: cell
dds: cyclonedds
domain_id: 3
profile: lan
services:
  - {name: shell, executable: sh, args: ["-c", "echo hi"], config: cfg.yaml, env: {X: "1"}}
  - {name: abs, executable: /bin/sh, dds: fastdds, namespace: lab}
)", "cell.yaml");
  PlanOptions options{std::nullopt, "/nonexistent:/bin:/usr/bin", std::nullopt, {}, Runtime::Process, {}};
};

TEST_F(PlanTest, ResolvesProgramsArgvAndEnvironment) {
  auto plan = make_plan(deployment, options);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->size(), 2U);
  const auto& p = (*plan)[0];
  EXPECT_EQ(p.program, fs::path("/bin/sh"));
  EXPECT_EQ(p.argv, (std::vector<std::string>{"sh", "-c", "echo hi", "--config", "cfg.yaml"}));
  EXPECT_EQ(p.env.at("HRC_DDS"), "cyclonedds");
  EXPECT_EQ(p.env.at("HRC_DOMAIN_ID"), "3");
  EXPECT_EQ(p.env.at("HRC_NAMESPACE"), "hrc");
  EXPECT_EQ(p.env.at("HRC_DDS_PROFILE"), "lan");
  EXPECT_EQ(p.env.at("HRC_SERVICE_NAME"), "shell");
  EXPECT_EQ(p.env.at("X"), "1");
  EXPECT_EQ((*plan)[1].env.at("HRC_DDS"), "fastdds");
  EXPECT_EQ((*plan)[1].env.at("HRC_NAMESPACE"), "lab");
}

TEST_F(PlanTest, DdsOverrideWinsEverywhere) {
  options.dds = DdsVendor::FastDds;
  auto plan = make_plan(deployment, options);
  ASSERT_TRUE(plan);
  for (const auto& p : *plan) EXPECT_EQ(p.env.at("HRC_DDS"), "fastdds");
}

TEST_F(PlanTest, OnlySelectsSubsetAndRejectsUnknownNames) {
  options.only = {"abs"};
  auto plan = make_plan(deployment, options);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->size(), 1U);
  EXPECT_EQ((*plan)[0].name, "abs");
  options.only = {"nope"};
  auto bad = make_plan(deployment, options);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().exit_code, exit_code::kUsage);
  EXPECT_NE(bad.error().message.find("abs, shell"), std::string::npos) << bad.error().message;
}

TEST_F(PlanTest, MissingExecutableIsDependencyUnavailable) {
  deployment.services[0].executable = "hrc-no-such-program";
  options.bin_dir = "/nonexistent/bin";
  auto plan = make_plan(deployment, options);
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().exit_code, exit_code::kDependencyUnavailable);
  EXPECT_NE(plan.error().message.find("hrc-no-such-program"), std::string::npos);
  EXPECT_NE(plan.error().message.find("/nonexistent/bin"), std::string::npos);
}

TEST_F(PlanTest, BinDirIsSearchedBeforePath) {
  EXPECT_EQ(resolve_executable("sh", fs::path("/usr/bin"), "/bin"), fs::path("/usr/bin/sh"));
  EXPECT_EQ(resolve_executable("sh", std::nullopt, "/bin"), fs::path("/bin/sh"));
}

TEST_F(PlanTest, DescribeShowsCommandAndEnvironment) {
  auto text = describe_plan(deployment, *make_plan(deployment, options));
  EXPECT_NE(text.find("command: /bin/sh -c 'echo hi' --config cfg.yaml"), std::string::npos) << text;
  EXPECT_NE(text.find("HRC_DDS=cyclonedds"), std::string::npos) << text;
}

// --runtime podman: the same executable, argv and HRC_* environment, as `podman run` of the image.
TEST_F(PlanTest, PodmanRuntimeWrapsEachServiceInPodmanRun) {
  auto dir = fs::temp_directory_path() / ("hrc_test_plan_podman_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::FILE* f = std::fopen((dir / "podman").c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("#!/bin/sh\n", f);
  std::fclose(f);
  fs::permissions(dir / "podman", fs::perms::owner_all);
  options.path_env = dir.string();
  options.runtime = Runtime::Podman;
  options.container.image = "localhost/hrc-runtime:test";
  options.container.working_dir = "/work/cell";
  deployment.services[1].image = "localhost/hrc-runtime-torch:latest";  // `image:` wins over --image
  deployment.services[1].volumes = {"models:/models:ro", "/var/lib/hrc:/state"};
  auto plan = make_plan(deployment, options);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->size(), 2U);
  const auto& p = (*plan)[0];
  EXPECT_EQ(p.program, dir / "podman");
  EXPECT_EQ(p.container, "hrc-d3-hrc-shell");
  EXPECT_EQ((*plan)[1].container, "hrc-d3-lab-abs");
  const auto& a = p.argv;
  auto has = [&a](const std::vector<std::string>& seq) {
    return std::search(a.begin(), a.end(), seq.begin(), seq.end()) != a.end();
  };
  EXPECT_TRUE(has({"podman", "--runtime", "runc", "--cgroup-manager", "cgroupfs", "run", "--rm", "--replace"}));
  EXPECT_TRUE(has({"--network=host"}));
  EXPECT_TRUE(has({"--ulimit=nofile=1024:1024", "--ulimit=nproc=4096:4096"}));
  EXPECT_TRUE(has({"--name", "hrc-d3-hrc-shell"}));
  EXPECT_TRUE(has({"--env", "HRC_DDS=cyclonedds"}));
  EXPECT_TRUE(has({"--env", "HRC_DOMAIN_ID=3"}));
  EXPECT_TRUE(has({"--env", "HRC_SERVICE_NAME=shell"}));
  EXPECT_TRUE(has({"--env", "X=1"}));
  EXPECT_TRUE(has({"--volume", "/work/cell/cfg.yaml:/work/cell/cfg.yaml:ro"}));
  // The image, then exactly the process runtime's argv with the config made absolute.
  EXPECT_TRUE(has({"localhost/hrc-runtime:test", "sh", "-c", "echo hi", "--config", "/work/cell/cfg.yaml"}));
  EXPECT_EQ(a.back(), "/work/cell/cfg.yaml");
  EXPECT_EQ(p.image, "localhost/hrc-runtime:test");
  EXPECT_EQ((*plan)[1].image, "localhost/hrc-runtime-torch:latest");
  const auto& b = (*plan)[1].argv;
  EXPECT_NE(std::find(b.begin(), b.end(), "/work/cell/models:/models:ro"), b.end());  // relative: to the cwd
  EXPECT_NE(std::find(b.begin(), b.end(), "/var/lib/hrc:/state"), b.end());
  EXPECT_EQ((*plan)[1].argv.back(), "/bin/sh");  // the path is taken inside the image, unchanged
  EXPECT_EQ((*plan)[1].argv[(*plan)[1].argv.size() - 2], "localhost/hrc-runtime-torch:latest");
  EXPECT_NE(describe_plan(deployment, *plan).find("container: hrc-d3-hrc-shell"), std::string::npos);
  fs::remove_all(dir);
}

TEST_F(PlanTest, PodmanRuntimeWithoutPodmanIsDependencyUnavailable) {
  options.path_env = "/nonexistent";
  options.runtime = Runtime::Podman;
  auto plan = make_plan(deployment, options);
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().exit_code, exit_code::kDependencyUnavailable);
  EXPECT_NE(plan.error().message.find("podman not found"), std::string::npos) << plan.error().message;
}

TEST(Runtime, ParsesAndNamesContainers) {
  EXPECT_EQ(parse_runtime("podman"), Runtime::Podman);
  EXPECT_EQ(parse_runtime("process"), Runtime::Process);
  EXPECT_FALSE(parse_runtime("docker"));
  EXPECT_EQ(container_name(7, "lab/a", "mocap"), "hrc-d7-lab-a-mocap");
}

TEST(StateFile, DefaultPathPrefersXdgRuntimeDir) {
  EXPECT_EQ(default_state_file("cell", "/run/user/1000", 1000), fs::path("/run/user/1000/hrc/launch-cell.json"));
  EXPECT_EQ(default_state_file("cell", nullptr, 1000), fs::path("/tmp/hrc-1000/launch-cell.json"));
  EXPECT_EQ(default_state_file("cell", "", 7), fs::path("/tmp/hrc-7/launch-cell.json"));
}

TEST(StateFile, RoundTripsThroughDisk) {
  auto dir = fs::temp_directory_path() / ("hrc_test_launch_state_" + std::to_string(::getpid()));
  auto file = dir / "sub" / "launch-cell.json";
  LaunchState st{"cell", 42, true, {{"mocap", 123, "fastdds", 2, "running"}, {"planner", 0, "cyclonedds", 0, "gave-up"}}};
  ASSERT_TRUE(write_state_file(file, st));
  auto back = read_state_file(file);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->launcher_pid, 42);
  ASSERT_NE(back->find("mocap"), nullptr);
  EXPECT_EQ(back->find("mocap")->pid, 123);
  EXPECT_EQ(back->find("planner")->status, "gave-up");
  EXPECT_EQ(back->find("nope"), nullptr);
  fs::remove_all(dir);
}

TEST(StateFile, RejectsGarbage) {
  auto r = parse_state("{\"x\": 1}", "f.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("f.json"), std::string::npos);
}

}  // namespace
