// What storing the acting position costs the frame path: a synchronous TaskStore::save_position
// (what the service did before) against StoreWriter::post_position (what it does now), on SQLite
// (a temporary file) and on PostgreSQL (a private server on a Unix socket, as the tests start it;
// skipped with a note when PostgreSQL is not installed), in the same run. Prints JSON.
// Usage: bench_collab_store [--writes 200]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "authored_task_fixture.hpp"
#include "core/store/store_writer.hpp"
#include "core/task_store.hpp"
#include "postgres_server.hpp"

namespace hc = hrc::collaboration;
using Clock = std::chrono::steady_clock;

namespace {

struct Figures {
  double sync_us{0}, post_us{0}, drain_ms{0};
};

double us_since(Clock::time_point t0, int n) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n;
}

/// `writes` positions written one by one, then posted to a writer (and the time it takes to drain).
bool measure(const std::string& location, int writes, Figures& f, std::string& why) {
  auto store = hc::TaskStore::open(location, "bench");
  if (!store) {
    why = store.error().message;
    return false;
  }
  if (auto s = store->save(hc::testing::make_task()); !s) {
    why = s.error().message;
    return false;
  }
  auto position = [](int i) {
    return std::vector<hc::RobotPosition>{{"arm", static_cast<std::size_t>(i % 13), 0.01 * (i % 100)}, {"cam", 1, 0.5}};
  };
  auto t0 = Clock::now();
  for (int i = 0; i < writes; ++i)
    if (auto s = store->save_position("assembly", position(i)); !s) {
      why = s.error().message;
      return false;
    }
  f.sync_us = us_since(t0, writes);
  auto writer = hc::store::StoreWriter::open(location, "bench");
  if (!writer) {
    why = writer.error().message;
    return false;
  }
  t0 = Clock::now();
  for (int i = 0; i < writes; ++i) (*writer)->post_position("assembly", position(i));
  f.post_us = us_since(t0, writes);
  const auto t1 = Clock::now();
  if (!(*writer)->flush(std::chrono::seconds(30))) {
    why = "the writer did not drain in 30 s";
    return false;
  }
  f.drain_ms = std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  return true;
}

void print(const char* name, const Figures& f, bool last) {
  std::printf("    \"%s\": {\"sync_write_us\": %.1f, \"post_us\": %.3f, \"frame_path_speedup\": %.0f, \"drain_ms\": %.2f}%s\n",
              name, f.sync_us, f.post_us, f.sync_us / f.post_us, f.drain_ms, last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  int writes = 200;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--writes") && i + 1 < argc) {
      writes = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_collab_store [--writes N]\n");
      return 2;
    }
  }
  if (writes < 1 || writes > 100000) {
    std::fprintf(stderr, "error: --writes must be in [1, 100000]\n");
    return 2;
  }
  std::string why;
  Figures sqlite;
  const auto file = std::filesystem::temp_directory_path() / ("bench_collab_store_" + std::to_string(::getpid()) + ".db");
  const bool ok = measure(file.string(), writes, sqlite, why);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  if (!ok) {
    std::fprintf(stderr, "error: sqlite: %s\n", why.c_str());
    return 1;
  }
  Figures pg;
  std::string pg_note;
  auto server = hc::testing::PostgresServer::start(why);
  if (!server) pg_note = "not measured: " + why;
  else if (!measure(server->uri(), writes, pg, why)) pg_note = "failed: " + why;

  std::printf("{\n  \"benchmark\": \"bench_collab_store\",\n  \"writes\": %d,\n", writes);
  std::printf("  \"what\": \"per acting-position write on the frame path: synchronous TaskStore::save_position"
              " (before) vs StoreWriter::post_position (now); drain = time until the writer has stored them all;"
              " the private PostgreSQL server runs with fsync=off, as in the tests\",\n");
  std::printf("  \"stores\": {\n");
  print("sqlite", sqlite, !pg_note.empty());
  if (pg_note.empty()) print("postgresql_unix_socket", pg, true);
  std::printf("  }%s\n", pg_note.empty() ? "" : ",");
  if (!pg_note.empty()) std::printf("  \"postgresql\": \"%s\"\n", pg_note.c_str());
  std::printf("}\n");
  return 0;
}
