// One acting service per scope of a task store (core/store/instance_lock.hpp), on both databases:
// a second holder is refused with who holds the scope; a scope freed while one waits is taken; on
// PostgreSQL, a lock that a broken connection gave away is reported lost, and one that no one else
// took is taken back after a server restart. A holder that is killed frees its scope at once:
// CollabServiceTest.ASecondServiceOfTheSameInstanceIsRefused (real processes).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <future>
#include <thread>

#include "core/store/instance_lock.hpp"
#include "core/store/sql_connection.hpp"
#include "postgres_server.hpp"
#include "store_databases.hpp"

namespace hc = hrc::collaboration;
namespace hs = hrc::collaboration::store;
using namespace std::chrono_literals;
using hc::testing::Db;
using hc::testing::PostgresServer;

namespace {

using Lock = std::unique_ptr<hs::InstanceLock>;

class InstanceLockTest : public hc::testing::StoreLocationTest {
 protected:
  hc::Result<Lock> take(const std::string& scope, double wait_s = 0.0, std::function<void(const std::string&)> on_wait = {}) {
    hs::InstanceLock::Options o;
    o.wait_s = wait_s;
    o.on_wait = std::move(on_wait);
    return hs::InstanceLock::acquire(location_, scope, o);
  }
};

INSTANTIATE_TEST_SUITE_P(Databases, InstanceLockTest, ::testing::Values(Db::Sqlite, Db::Postgres), hc::testing::db_name);

bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  for (const auto until = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < until;) {
    if (pred()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return pred();
}

/// Backend pids holding a scope lock (advisory class 7283002), seen from another session.
std::vector<std::string> scope_lock_holders(hs::SqlConnection& db) {
  auto rows = db.query("SELECT pid FROM pg_locks WHERE locktype = 'advisory' AND classid = 7283002 AND granted");
  std::vector<std::string> pids;
  if (rows)
    for (const auto& r : *rows) pids.push_back(r[0]);
  return pids;
}

}  // namespace

TEST_P(InstanceLockTest, OneServicePerScope) {
  auto a = take("cell/collaboration");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ((*a)->lost(), "");

  const auto b = take("cell/collaboration");
  ASSERT_FALSE(b) << "a second holder of the same scope";
  EXPECT_EQ(b.error().code, hc::ErrorCode::Conflict);
  const std::string& why = b.error().message;
  EXPECT_NE(why.find("scope 'cell/collaboration'"), std::string::npos) << why;
  EXPECT_NE(why.find("is held by pid " + std::to_string(::getpid()) + " on host "), std::string::npos) << why;
  EXPECT_NE(why.find(", since 20"), std::string::npos) << why;

  auto other = take("cell/collaboration-2");
  ASSERT_TRUE(other) << "another scope of the same store: " << other.error().message;

  a->reset();  // released; on PostgreSQL the server ends the session a moment later
  auto again = take("cell/collaboration", 5.0);
  ASSERT_TRUE(again) << again.error().message;
}

TEST_P(InstanceLockTest, AScopeFreedWhileWaitingIsTaken) {
  auto a = take("cell/collaboration");
  ASSERT_TRUE(a) << a.error().message;
  std::atomic<int> told{0};
  std::string holder;
  auto b = std::async(std::launch::async, [&] {
    return take("cell/collaboration", 10.0, [&](const std::string& h) {
      holder = h;
      ++told;
    });
  });
  ASSERT_TRUE(eventually([&] { return told > 0; }, 5s)) << "the waiting side says who it waits for";
  a->reset();
  ASSERT_EQ(b.wait_for(10s), std::future_status::ready);
  auto got = b.get();
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_EQ(told, 1) << "said once";
  EXPECT_NE(holder.find("pid " + std::to_string(::getpid())), std::string::npos) << holder;
}

TEST(InstanceLockErrors, AStoreInADirectoryThatDoesNotExistIsAnIoError) {
  const auto r = hs::InstanceLock::acquire("/nonexistent-dir/collab.db", "hrc/collaboration", {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, hc::ErrorCode::Io);
  EXPECT_NE(r.error().message.find("/nonexistent-dir/collab.db"), std::string::npos) << r.error().message;
}

TEST(InstanceLockPostgres, ALockGivenAwayByABrokenConnectionIsReportedLost) {
  // A's session is ended by the server (as when the network to it broke), B takes the scope, and
  // A, on its next check, finds it taken.
  std::string why;
  PostgresServer* pg = hc::testing::shared_server(why);
  ASSERT_NE(pg, nullptr) << why;
  ASSERT_TRUE(pg->create_database("lost", why)) << why;
  hs::InstanceLock::Options slow;
  slow.check_period_s = 3.0;  // A does not check again before B has the scope
  auto a = hs::InstanceLock::acquire(pg->uri("lost"), "cell/collaboration", slow);
  ASSERT_TRUE(a) << a.error().message;

  auto admin = hs::open_postgres(pg->uri("lost")).value();
  const auto holders = scope_lock_holders(*admin);
  ASSERT_EQ(holders.size(), 1u);
  ASSERT_TRUE(admin->query("SELECT pg_terminate_backend(?)", {holders[0]}));
  hs::InstanceLock::Options wait;
  wait.wait_s = 2.0;
  auto b = hs::InstanceLock::acquire(pg->uri("lost"), "cell/collaboration", wait);
  ASSERT_TRUE(b) << b.error().message;

  ASSERT_TRUE(eventually([&] { return !(*a)->lost().empty(); }, 10s)) << "A never noticed";
  const std::string lost = (*a)->lost();
  EXPECT_NE(lost.find("broke, and pid " + std::to_string(::getpid())), std::string::npos) << lost;
  EXPECT_NE(lost.find("took scope 'cell/collaboration'"), std::string::npos) << lost;
  EXPECT_EQ((*b)->lost(), "");
}

TEST(InstanceLockPostgres, AServerRestartGivesTheLockBackWhenNoOneTookIt) {
  std::string why;
  auto pg = PostgresServer::start(why);  // its own server: it is restarted
  ASSERT_NE(pg, nullptr) << why;
  hs::InstanceLock::Options fast;
  fast.check_period_s = 0.2;
  auto a = hs::InstanceLock::acquire(pg->uri(), "cell/collaboration", fast);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(pg->restart(why)) << why;

  auto admin = hs::open_postgres(pg->uri()).value();
  ASSERT_TRUE(eventually([&] { return scope_lock_holders(*admin).size() == 1; }, 10s)) << "not taken back";
  EXPECT_EQ((*a)->lost(), "");
  const auto b = hs::InstanceLock::acquire(pg->uri(), "cell/collaboration", {});
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, hc::ErrorCode::Conflict) << b.error().message;
}
