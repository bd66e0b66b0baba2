// The task store on both of its databases: SQLite (a file, the default) and PostgreSQL (a private
// server on a Unix socket, started by the test): save / load / resume / meta, several connections
// on one database, clear errors, a PostgreSQL server that restarts under it; the position writer
// (its own thread) with a server that is down or frozen.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <filesystem>
#include <random>
#include <thread>

#include "authored_task_fixture.hpp"
#include "core/collaboration_model.hpp"
#include "core/store/store_writer.hpp"
#include "core/store/sql_connection.hpp"
#include "core/task_json.hpp"
#include "core/task_store.hpp"
#include "postgres_server.hpp"
#include "store_databases.hpp"

namespace hc = hrc::collaboration;
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hc::testing::make_task;
using hc::testing::Db;
using hc::testing::db_name;
using hc::testing::PostgresServer;
using hc::testing::shared_server;

namespace {

class TaskStoreTest : public hc::testing::StoreLocationTest {
 protected:
  hc::TaskStore open() {
    auto s = hc::TaskStore::open(location_);
    EXPECT_TRUE(s) << s.error().message;
    return std::move(s).value();
  }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Databases, TaskStoreTest, ::testing::Values(Db::Sqlite, Db::Postgres), db_name);

TEST_P(TaskStoreTest, SaveLoadListRemove) {
  {
    auto store = open();
    ASSERT_TRUE(store.save(make_task()));
    EXPECT_EQ(store.load("missing").error().code, hc::ErrorCode::NotFound);
  }
  auto store = open();  // reopen: the data is in the database
  EXPECT_EQ(store.list().value(), std::vector<std::string>{"assembly"});
  auto t = store.load("assembly");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->current_group, (std::vector<std::size_t>{3, 0}));
  EXPECT_EQ(t->robots[0].groups().size(), make_task().robots[0].groups().size());
  ASSERT_TRUE(store.save(make_task()));  // saving again replaces, never duplicates
  EXPECT_EQ(store.list().value().size(), 1u);
  ASSERT_TRUE(store.remove("assembly"));
  EXPECT_TRUE(store.list()->empty());
  EXPECT_EQ(store.load_progress("assembly", "arm").error().code, hc::ErrorCode::NotFound);
}

TEST_P(TaskStoreTest, ResumeAfterRestartFromSavedProgress) {
  auto task = make_task();
  task.current_group.clear();
  std::vector<std::size_t> before;
  {
    auto store = open();
    ASSERT_TRUE(store.save(task));
    auto model = hc::CollaborationModel::create(task, {}).value();
    // Act with the authored clip itself up to 14 s, persisting each activation like a node would.
    for (const auto& f : task.clip.frames) {
      if (f.t > 14.0) break;
      for (const auto& e : model.push(f)) {
        if (auto* a = std::get_if<hc::GroupActivated>(&e)) {
          ASSERT_TRUE(store.save_progress(task.name, a->robot, a->group));
        }
      }
    }
    before = model.current_groups();
    ASSERT_GT(before[0], 2u);
  }
  auto store = open();  // "restart"
  auto loaded = store.load(task.name).value();
  EXPECT_EQ(loaded.current_group, before);
  auto model = hc::CollaborationModel::create(loaded, {}).value();
  EXPECT_EQ(model.current_groups(), before);
}

TEST_P(TaskStoreTest, ProgressInsideASynchronizeGroupSurvivesARestart) {
  // The model is in a Synchronize / Empty group at 14 s; its progress there is stored (as the
  // service does, throttled), and a model created from the reloaded task resumes at it.
  auto task = make_task();
  task.current_group.clear();
  std::size_t group = 0;
  double progress = 0.0;
  {
    auto store = open();
    auto model = hc::CollaborationModel::create(task, {}).value();
    for (const auto& f : task.clip.frames) {
      if (f.t > 14.0) break;
      for (const auto& e : model.push(f))
        if (auto* p = std::get_if<hc::SyncProgress>(&e); p && p->robot == "arm") {
          group = p->group;
          progress = p->progress;
        }
    }
    ASSERT_EQ(model.current_groups()[0], group);
    ASSERT_GT(progress, 0.1);
    ASSERT_LT(progress, 0.95);
    EXPECT_DOUBLE_EQ(model.current_progress()[0], progress);
    task.current_group = model.current_groups();
    task.current_progress = model.current_progress();
    ASSERT_TRUE(store.save(task));
    // A fraction outside [0, 1] is refused and the stored one is kept.
    const auto bad = store.save_group_progress(task.name, "arm", group, 1.5);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("must be in [0, 1]"), std::string::npos) << bad.error().message;
    auto bad_task = task;
    bad_task.current_progress[0] = -0.1;
    EXPECT_EQ(store.save(bad_task).error().code, hc::ErrorCode::InvalidArgument);
  }
  auto store = open();
  auto loaded = store.load(task.name).value();
  ASSERT_EQ(loaded.current_progress.size(), task.robots.size());
  EXPECT_EQ(loaded.current_progress[0], progress);  // exactly: stored in its shortest exact form
  auto model = hc::CollaborationModel::create(loaded, {}).value();
  EXPECT_EQ(model.current_groups()[0], group);
  EXPECT_DOUBLE_EQ(model.current_progress()[0], progress);
  // Progress recorded in another group than the current one is not applied.
  ASSERT_TRUE(store.save_progress(task.name, "arm", group + 1));
  EXPECT_DOUBLE_EQ(store.load(task.name).value().current_progress[0], 0.0);
}

TEST_P(TaskStoreTest, MetaValuesSurviveReopenAndReplace) {
  {
    auto store = open();
    EXPECT_EQ(store.meta("active_task").error().code, hc::ErrorCode::NotFound);
    ASSERT_TRUE(store.set_meta("active_task", "first"));
    ASSERT_TRUE(store.set_meta("active_task", "assembly"));
    ASSERT_TRUE(store.set_meta("quote", "it's \"quoted\" ? and ; DROP TABLE tasks"));  // bound, never spliced
  }
  auto store = open();
  EXPECT_EQ(store.meta("active_task").value(), "assembly");
  EXPECT_EQ(store.meta("quote").value(), "it's \"quoted\" ? and ; DROP TABLE tasks");
}

TEST_P(TaskStoreTest, ServicesOpeningOneFreshDatabaseAtOnceAllSucceedAndSeeEachOther) {
  // Four services start together on one empty database (a cell's shared store): every one creates
  // the schema if needed, saves its task, and each sees the others'.
  constexpr int kServices = 4;
  std::vector<std::string> errors(kServices);
  std::vector<std::thread> threads;
  for (int i = 0; i < kServices; ++i)
    threads.emplace_back([&, i] {
      auto store = hc::TaskStore::open(location_);
      if (!store) {
        errors[i] = store.error().message;
        return;
      }
      auto task = make_task();
      task.name = "task" + std::to_string(i);
      if (auto s = store->save(task); !s) errors[i] = s.error().message;
    });
  for (auto& t : threads) t.join();
  for (const auto& e : errors) EXPECT_EQ(e, "");
  auto a = open();
  auto b = open();
  EXPECT_EQ(a.list().value(), (std::vector<std::string>{"task0", "task1", "task2", "task3"}));
  ASSERT_TRUE(a.save_progress("task2", "arm", 5));
  EXPECT_EQ(b.load("task2").value().current_group[0], 5u);
}

TEST_P(TaskStoreTest, ServicesSharingOneStoreKeepTheirOwnPositionAndState) {
  // Two stations act the same task from one database: each has its own position and state.
  auto a = hc::TaskStore::open(location_, "cellA").value();
  auto b = hc::TaskStore::open(location_, "cellB").value();
  ASSERT_TRUE(a.save(make_task()));  // acting at {3, 0} in cellA
  EXPECT_EQ(b.list().value(), std::vector<std::string>{"assembly"}) << "tasks are shared";
  EXPECT_EQ(b.load("assembly").value().current_group, (std::vector<std::size_t>{0, 0})) << "cellB has not acted";
  ASSERT_TRUE(b.save_position("assembly", {{"arm", 7, 0.5}}));
  ASSERT_TRUE(a.set_meta("active_task", "assembly"));
  ASSERT_TRUE(b.set_meta("active_task", "other"));
  EXPECT_EQ(a.load("assembly").value().current_group, (std::vector<std::size_t>{3, 0}));
  EXPECT_EQ(b.load("assembly").value().current_group[0], 7u);
  EXPECT_EQ(a.meta("active_task").value(), "assembly");
  EXPECT_EQ(b.meta("active_task").value(), "other");
  EXPECT_EQ(a.meta_entries().value().size(), 1u);
  const auto where = a.positions("assembly").value();  // everyone's, from either
  ASSERT_EQ(where.size(), 3u);
  EXPECT_EQ(where[0].scope, "cellA");
  EXPECT_EQ(where[0].position.robot, "arm");
  EXPECT_EQ(where[0].position.group, 3u);
  EXPECT_EQ(where[1].position.robot, "cam");
  EXPECT_EQ(where[2].scope, "cellB");
  EXPECT_EQ(where[2].position.group, 7u);
  EXPECT_EQ(where[2].position.progress, 0.5);
  // Removing the task removes it for everyone, with every scope's position.
  ASSERT_TRUE(b.remove("assembly"));
  EXPECT_EQ(a.load("assembly").error().code, hc::ErrorCode::NotFound);
  EXPECT_EQ(a.load_progress("assembly", "arm").error().code, hc::ErrorCode::NotFound);
}

TEST_P(TaskStoreTest, AStoreOfTheFirstLayoutIsMigratedIntoTheOpeningScope) {
  // The layout before scopes: progress, group_progress and meta, one service per database.
  {
    auto c = (hc::store::is_postgres_uri(location_) ? hc::store::open_postgres(location_)
                                                    : hc::store::open_sqlite(location_)).value();
    for (const char* sql :
         {"CREATE TABLE tasks(name TEXT PRIMARY KEY, json TEXT NOT NULL, updated TEXT DEFAULT CURRENT_TIMESTAMP)",
          "CREATE TABLE progress(task TEXT NOT NULL, robot TEXT NOT NULL, group_index BIGINT NOT NULL, PRIMARY KEY(task, robot))",
          "CREATE TABLE group_progress(task TEXT NOT NULL, robot TEXT NOT NULL, group_index BIGINT NOT NULL,"
          " fraction DOUBLE PRECISION NOT NULL, PRIMARY KEY(task, robot))",
          "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL)",
          "INSERT INTO progress VALUES('assembly', 'arm', 5)",
          "INSERT INTO group_progress VALUES('assembly', 'arm', 5, 0.25)",
          "INSERT INTO meta VALUES('active_task', 'assembly')"})
      ASSERT_TRUE(c->execute(sql)) << sql;
    ASSERT_TRUE(c->execute("INSERT INTO tasks(name, json) VALUES(?, ?)",
                           {std::string("assembly"), hc::task_to_json(make_task())}));
  }
  for (int reopen = 0; reopen < 2; ++reopen) {  // migrated once, then as stored
    auto store = hc::TaskStore::open(location_, "hrc/collaboration");
    ASSERT_TRUE(store) << store.error().message;
    const auto t = store->load("assembly").value();
    EXPECT_EQ(t.current_group[0], 5u) << reopen;
    EXPECT_EQ(t.current_progress[0], 0.25) << reopen;
    EXPECT_EQ(store->meta("active_task").value(), "assembly") << reopen;
  }
  EXPECT_EQ(hc::TaskStore::open(location_, "other").value().meta("active_task").error().code, hc::ErrorCode::NotFound);
  auto c = (hc::store::is_postgres_uri(location_) ? hc::store::open_postgres(location_)
                                                  : hc::store::open_sqlite(location_)).value();
  for (const char* old : {"progress", "group_progress", "meta"})
    EXPECT_TRUE(c->query(c->table_exists_sql(), {std::string(old)}).value().empty()) << old << " is dropped";
  // An older service, still running on the first layout, writes it again: the next open migrates
  // once more, and what is already in the new tables wins.
  ASSERT_TRUE(c->execute("CREATE TABLE progress(task TEXT NOT NULL, robot TEXT NOT NULL, group_index BIGINT NOT NULL,"
                         " PRIMARY KEY(task, robot))"));
  ASSERT_TRUE(c->execute("INSERT INTO progress VALUES('assembly', 'arm', 2), ('assembly', 'cam', 4)"));
  auto store = hc::TaskStore::open(location_, "hrc/collaboration");
  ASSERT_TRUE(store) << store.error().message;
  EXPECT_EQ(store->load("assembly").value().current_group, (std::vector<std::size_t>{5, 4}));
}

TEST(TaskStoreSqlite, AReaderDoesNotHoldUpTheServicesWrites) {
  // A reader in the middle of a read (hrc collab tasks, a backup) while the service writes. With
  // SQLite's default journal the write would wait for the reader, then fail: "database is locked".
  const auto file = fs::temp_directory_path() / ("test_collab_store_reader_" + std::to_string(::getpid()) + ".db");
  {
    auto service = hc::TaskStore::open(file.string()).value();
    ASSERT_TRUE(service.save(make_task()));
    auto reader = hc::store::open_sqlite(file.string()).value();
    ASSERT_TRUE(reader->execute("BEGIN"));
    ASSERT_EQ(reader->query("SELECT name FROM tasks").value().size(), 1u);  // the read is under way
    const auto written = service.save_position("assembly", {{"arm", 6, 0.5}});
    EXPECT_TRUE(written) << written.error().message;
    EXPECT_EQ(reader->query("SELECT group_index FROM acting_group WHERE robot = 'arm'").value()[0][0], "3")
        << "the reader keeps its snapshot";
    ASSERT_TRUE(reader->execute("COMMIT"));
    EXPECT_EQ(service.load("assembly").value().current_group[0], 6u);
  }
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
}

TEST(TaskStoreErrors, AnSqliteFileThatCannotBeCreatedIsAnIoError) {
  auto r = hc::TaskStore::open("/nonexistent-dir/x/y.db");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, hc::ErrorCode::Io);
  EXPECT_NE(r.error().message.find("/nonexistent-dir/x/y.db"), std::string::npos) << r.error().message;
}

TEST(TaskStoreErrors, AnUnreachableServerNamesTheLocationButNotThePassword) {
  auto r = hc::TaskStore::open("postgresql://hrc:s3cret@/hrc?host=/nonexistent-socket-dir");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, hc::ErrorCode::Io);
  const auto& m = r.error().message;
  EXPECT_NE(m.find("postgresql://hrc:***@/hrc?host=/nonexistent-socket-dir"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot connect"), std::string::npos) << m;
  EXPECT_EQ(m.find("s3cret"), std::string::npos) << m;
}

TEST(TaskStoreErrors, AMissingDatabaseIsNamed) {
  std::string why;
  PostgresServer* pg = shared_server(why);
  ASSERT_NE(pg, nullptr) << why;
  auto r = hc::TaskStore::open(pg->uri("no_such_db"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("\"no_such_db\" does not exist"), std::string::npos) << r.error().message;
}

TEST(TaskStoreErrors, PasswordsAreRedacted) {
  using hc::store::redact_password;
  EXPECT_EQ(redact_password("postgresql://u:pw@db.local:5432/hrc"), "postgresql://u:***@db.local:5432/hrc");
  EXPECT_EQ(redact_password("postgres://u@h/hrc?password=pw&sslmode=require"), "postgres://u@h/hrc?password=***&sslmode=require");
  EXPECT_EQ(redact_password("postgresql:///hrc?host=/run/postgresql"), "postgresql:///hrc?host=/run/postgresql");
  EXPECT_EQ(redact_password("/var/lib/hrc/collaboration.db"), "/var/lib/hrc/collaboration.db");
  EXPECT_TRUE(hc::store::is_postgres_uri("postgres://h/db"));
  EXPECT_FALSE(hc::store::is_postgres_uri("postgresql.db"));
}

TEST(TaskStorePostgres, KeepsWorkingAcrossAServerRestart) {
  // Its own server: this test stops and restarts it. A stop breaks the connection; the store
  // reports the outage clearly, then reconnects by itself once the server is back.
  std::string why;
  auto pg = PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  auto store = hc::TaskStore::open(pg->uri()).value();
  ASSERT_TRUE(store.save(make_task()));

  ASSERT_TRUE(pg->restart(why)) << why;
  ASSERT_TRUE(store.save_progress("assembly", "arm", 4)) << "a single statement after a restart";
  auto task = make_task();
  task.current_group = {5, 1};
  ASSERT_TRUE(pg->restart(why)) << why;
  const auto saved = store.save(task);
  ASSERT_TRUE(saved) << "a transaction after a restart: " << saved.error().message;
  EXPECT_EQ(store.load("assembly").value().current_group, (std::vector<std::size_t>{5, 1}));

  ASSERT_TRUE(pg->stop(why)) << why;
  const auto down = store.save_progress("assembly", "arm", 6);
  ASSERT_FALSE(down);
  EXPECT_EQ(down.error().code, hc::ErrorCode::Io);
  EXPECT_NE(down.error().message.find(pg->uri()), std::string::npos) << down.error().message;
  ASSERT_TRUE(pg->start_server(why)) << why;
  ASSERT_TRUE(store.save_progress("assembly", "arm", 6));
  EXPECT_EQ(store.load("assembly").value().current_group, (std::vector<std::size_t>{6, 1}));
}

TEST_P(TaskStoreTest, AnAbandonedWriterWritesNothingMore) {
  // The service lost its instance to another: what it posts after that must not land there.
  auto store = open();
  ASSERT_TRUE(store.save(make_task()));
  auto writer = hc::store::StoreWriter::open(location_).value();
  writer->post_position("assembly", {{"arm", 2, 0.5}});
  ASSERT_TRUE(writer->flush(5s));
  writer->abandon();
  writer->post_position("assembly", {{"arm", 4, 0.0}});
  writer->post_state("active_mode", "authoring");
  EXPECT_TRUE(writer->flush(1s)) << "nothing waits";
  writer.reset();  // and nothing is written on the way out
  EXPECT_EQ(store.load("assembly").value().current_group[0], 2u);
  EXPECT_FALSE(store.meta("active_mode"));
}

TEST_P(TaskStoreTest, TheWriterStoresTheLatestOfEachThing) {
  {
    auto store = open();
    ASSERT_TRUE(store.save(make_task()));
  }
  auto writer = hc::store::StoreWriter::open(location_).value();
  for (std::size_t g = 4; g <= 8; ++g) writer->post_position("assembly", {{"arm", g, 0.1 * static_cast<double>(g - 4)}, {"cam", 1, 0.0}});
  ASSERT_TRUE(writer->flush(5s));
  EXPECT_FALSE(writer->failing());
  auto task = open().load("assembly").value();
  EXPECT_EQ(task.current_group, (std::vector<std::size_t>{8, 1}));
  EXPECT_DOUBLE_EQ(task.current_progress[0], 0.4);
  // A task snapshot and state values; a position posted with them is newer and wins.
  auto snapshot = make_task();
  snapshot.current_group = {1, 1};
  writer->post_task(snapshot);
  writer->post_state("active_mode", "action");
  writer->post_state("active_mode", "authoring");
  writer->post_position("assembly", {{"arm", 2, 0.0}, {"cam", 2, 0.0}});
  ASSERT_TRUE(writer->flush(5s));
  EXPECT_EQ(open().load("assembly").value().current_group, (std::vector<std::size_t>{2, 2}));
  EXPECT_EQ(open().meta("active_mode").value(), "authoring");
  writer->post_position("assembly", {{"arm", 9, 0.25}});
  writer.reset();  // what is waiting is written before the writer goes
  EXPECT_EQ(open().load("assembly").value().current_group[0], 9u);
  // discard drops what is waiting
  writer = hc::store::StoreWriter::open(location_).value();
  writer->discard_position();
  EXPECT_TRUE(writer->flush(1s));
}

TEST(TaskStorePostgres, AFrozenServerNeverHoldsUpTheWriter) {
  std::string why;
  auto pg = PostgresServer::start(why);
  ASSERT_NE(pg, nullptr) << why;
  ASSERT_TRUE(hc::TaskStore::open(pg->uri()).value().save(make_task()));
  auto writer = hc::store::StoreWriter::open(pg->uri()).value();
  writer->post_position("assembly", {{"arm", 4, 0.0}});
  ASSERT_TRUE(writer->flush(5s));

  ASSERT_TRUE(pg->freeze(why)) << why;
  // Posting while the server hangs returns at once (the write waits in the writer's thread).
  auto posts = std::async(std::launch::async, [&] {
    writer->post_task(make_task());  // (at {3, 0}; the positions below are newer)
    for (std::size_t g = 5; g <= 9; ++g) writer->post_position("assembly", {{"arm", g, 0.5}});
    writer->post_state("active_mode", "authoring");
  });
  const bool returned = posts.wait_for(5s) == std::future_status::ready;
  EXPECT_TRUE(returned) << "post blocked on a frozen database";
  EXPECT_FALSE(writer->flush(300ms)) << "nothing can be written while the server is frozen";
  ASSERT_TRUE(pg->thaw(why)) << why;
  if (!returned) posts.wait();
  ASSERT_TRUE(writer->flush(20s)) << writer->last_error();
  auto task = hc::TaskStore::open(pg->uri()).value().load("assembly").value();
  EXPECT_EQ(task.current_group[0], 9u) << "the latest position is the one stored";
  EXPECT_DOUBLE_EQ(task.current_progress[0], 0.5);
  EXPECT_EQ(hc::TaskStore::open(pg->uri()).value().meta("active_mode").value(), "authoring");

  // Down: the writer says so, keeps the position and stores it when the server is back.
  ASSERT_TRUE(pg->stop(why)) << why;
  writer->post_position("assembly", {{"arm", 10, 0.0}});
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!writer->failing() && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  ASSERT_TRUE(writer->failing());
  EXPECT_NE(writer->last_error().find(pg->uri()), std::string::npos) << writer->last_error();
  ASSERT_TRUE(pg->start_server(why)) << why;
  ASSERT_TRUE(writer->flush(10s)) << writer->last_error();
  EXPECT_FALSE(writer->failing());
  EXPECT_EQ(hc::TaskStore::open(pg->uri()).value().load_progress("assembly", "arm").value(), 10u);
}
