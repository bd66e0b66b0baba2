#pragma once
// Test support: the two databases a task store runs on, for tests parameterised on both. SQLite
// is a fresh file in the temporary directory; PostgreSQL a fresh database on one private server
// (postgres_server.hpp) shared by the whole test program.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>

#include "postgres_server.hpp"

namespace hrc::collaboration::testing {

enum class Db { Sqlite, Postgres };

inline std::string db_name(const ::testing::TestParamInfo<Db>& i) { return i.param == Db::Sqlite ? "Sqlite" : "Postgres"; }

/// One private PostgreSQL server for the whole program; nullptr (and why) when it cannot start.
inline PostgresServer* shared_server(std::string& why) {
  static std::string reason;
  static std::unique_ptr<PostgresServer> server = PostgresServer::start(reason);
  why = reason;
  return server.get();
}

/// A fresh, empty store location of the parameter's kind, removed (SQLite) at the end.
class StoreLocationTest : public ::testing::TestWithParam<Db> {
 protected:
  void SetUp() override {
    static std::atomic<int> n{0};
    const std::string id = std::to_string(::getpid()) + "_" + std::to_string(n++);
    if (GetParam() == Db::Sqlite) {
      file_ = std::filesystem::temp_directory_path() / ("test_collab_store_" + id + ".db");
      location_ = file_.string();
      return;
    }
    std::string why;
    PostgresServer* pg = shared_server(why);
    ASSERT_NE(pg, nullptr) << why;
    ASSERT_TRUE(pg->create_database("t" + id, why)) << why;
    location_ = pg->uri("t" + id);
  }
  void TearDown() override {
    if (!file_.empty())
      for (const char* suffix : {"", "-wal", "-shm", "-instances"}) std::filesystem::remove(file_.string() + suffix);
  }

  std::string location_;
  std::filesystem::path file_;
};

}  // namespace hrc::collaboration::testing
