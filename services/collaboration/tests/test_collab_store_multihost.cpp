// The task store shared by two machines, simulated: two network namespaces joined by a veth pair
// (NetnsPair; nothing reaches the host's interfaces). PostgreSQL runs on host a and listens on its
// address with a password (scram-sha-256); `hrc-collab tasks` on host b stores a task there over
// TCP, and host a reads it. A wrong password and a network partition are clear errors, the latter
// within seconds; after the partition it works again. A service on host b that holds its instance
// loses it when host b vanishes, and stops when it comes back and finds it taken.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

#include "authored_task_fixture.hpp"
#include "child_process.hpp"
#include "core/store/instance_lock.hpp"
#include "core/task_json.hpp"
#include "core/task_store.hpp"
#include "netns_pair.hpp"
#include "postgres_server.hpp"

namespace {

namespace hc = hrc::collaboration;

struct Run {
  int code;
  std::string output;
  double seconds;
};

/// hrc-collab on host `ns`, with extra environment entries `env` ("K=V ...").
Run on_host(const std::string& ns, const std::string& args, const std::string& env = "") {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string cmd = "ip netns exec " + ns + " env " + env + " '" + HRC_COLLAB_TOOL + "' " + args + " 2>&1";
  Run r{-1, {}, 0.0};
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) r.output += buf;
    const int st = pclose(p);
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

/// Two hosts; PostgreSQL on host a, on its address with a password.
class StoreMultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    hosts = hrc::testing::NetnsPair::create(why);
    if (!hosts && why.rfind("needs root", 0) == 0) GTEST_SKIP() << why;
    ASSERT_NE(hosts, nullptr) << why;
    pg = hc::testing::PostgresServer::start(why, {hosts->a(), hosts->ip_a(), "cell-pw-1"});
    ASSERT_NE(pg, nullptr) << why;
  }
  std::unique_ptr<hrc::testing::NetnsPair> hosts;
  std::unique_ptr<hc::testing::PostgresServer> pg;
};

}  // namespace

TEST_F(StoreMultiHost, ATaskStoredFromOneHostIsReadOnTheOther) {
  const std::string task_file = pg->socket_dir() + "/assembly.json";
  std::ofstream(task_file) << hc::task_to_json(hc::testing::make_task());

  auto r = on_host(hosts->b(), "tasks import '" + task_file + "' --database '" + pg->tcp_uri() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("postgres:***@" + hosts->ip_a() + ":5432/hrc"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("cell-pw-1"), std::string::npos) << r.output;
  auto local = hc::TaskStore::open(pg->uri(), "hrc/collaboration");  // host a, over the Unix socket, the tool's scope
  ASSERT_TRUE(local) << local.error().message;
  EXPECT_EQ(local->load("assembly").value().current_group, (std::vector<std::size_t>{3, 0}));
  ASSERT_TRUE(local->save_progress("assembly", "arm", 6));
  r = on_host(hosts->b(), "tasks list --database '" + pg->tcp_uri() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("current group arm 6/"), std::string::npos) << r.output;

  // The password from the environment, as a cell file would pass it (PGPASSWORD or PGPASSFILE).
  const std::string no_password = "postgresql://postgres@" + hosts->ip_a() + ":5432/hrc";
  r = on_host(hosts->b(), "tasks list --database '" + no_password + "'", "PGPASSWORD=cell-pw-1");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 task in " + no_password), std::string::npos) << r.output;

  std::string wrong = pg->tcp_uri();
  wrong.replace(wrong.find("cell-pw-1"), 9, "bad-pw-22");
  r = on_host(hosts->b(), "tasks list --database '" + wrong + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("password authentication failed"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad-pw-22"), std::string::npos) << r.output;

  ASSERT_TRUE(hosts->set_link(false));
  r = on_host(hosts->b(), "tasks list --database '" + pg->tcp_uri() + "'");
  ASSERT_TRUE(hosts->set_link(true));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot connect"), std::string::npos) << r.output;
  // No answer to ARP makes it "No route to host" after about 3 s; a path that drops packets
  // silently would end at connect_timeout (5 s).
  EXPECT_LT(r.seconds, 30.0) << "the wait is bounded";
  std::printf("partitioned store: error after %.1f s\n", r.seconds);
  r = on_host(hosts->b(), "tasks list --database '" + pg->tcp_uri() + "'");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(StoreMultiHost, AServiceOnAHostThatVanishesLosesItsInstanceAndStopsWhenItComesBack) {
#ifndef HRC_COLLAB_SERVICE
  GTEST_SKIP() << "built without the DDS service";
#else
  using namespace std::chrono_literals;
  // The service on host b (DDS on its loopback only), its store on host a over TCP.
  const std::string cmd = std::string("exec '") + HRC_COLLAB_SERVICE + "' --config '" + HRC_SOURCE_DIR +
                          "/services/collaboration/config/default.yaml' --set 'collaboration.database=" +
                          pg->tcp_uri() + "' 2>&1";
  hrc::testing::ChildProcess svc({"/usr/sbin/ip", "netns", "exec", hosts->b(), "/bin/sh", "-c", cmd},
                                 {"HRC_DOMAIN_ID=" + std::to_string(hrc::testing::unique_domain_id(71)), "HRC_DDS=cyclonedds"});
  std::optional<std::string> started;
  for (const auto until = std::chrono::steady_clock::now() + 30s; !started && std::chrono::steady_clock::now() < until;)
    if (auto l = svc.read_line(1s); l && l->find("started on") != std::string::npos) started = l;
  ASSERT_TRUE(started) << svc.transcript();
  const auto held = [&] { return hc::store::InstanceLock::holder_of(pg->uri(), "hrc/collaboration"); };
  ASSERT_TRUE(held() && *held()) << "the service on b holds its instance";

  // Host b vanishes: the server ends its session when the keepalives go unanswered.
  ASSERT_TRUE(hosts->set_link(false));
  const auto t0 = std::chrono::steady_clock::now();
  bool freed = false;
  while (!freed && std::chrono::steady_clock::now() - t0 < 40s) {
    svc.read_line(500ms);
    auto h = held();
    freed = h && !*h;
  }
  const double freed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("instance of a vanished host freed after %.1f s\n", freed_s);
  if (!freed) (void)hosts->set_link(true);
  ASSERT_TRUE(freed) << "the server kept the session of a host that vanished";
  EXPECT_GT(freed_s, 4.0) << "not before the keepalives";

  // A service elsewhere takes the instance; host b comes back, and its service stops.
  auto taker = hc::store::InstanceLock::acquire(pg->uri(), "hrc/collaboration", {});
  ASSERT_TRUE(taker) << taker.error().message;
  ASSERT_TRUE(hosts->set_link(true));
  for (const auto until = std::chrono::steady_clock::now() + 60s; !svc.wait(0ms) && std::chrono::steady_clock::now() < until;)
    svc.read_line(500ms);
  while (svc.wait(0ms) && svc.read_line(100ms)) {
  }
  EXPECT_EQ(svc.wait(0ms), 4) << "exit_code::kConflict\n" << svc.transcript();
  EXPECT_NE(svc.transcript().find("instance lost: the connection to "), std::string::npos) << svc.transcript();
#endif
}

