// hrc-service: the LOST and two-process rules of ServiceMonitor, and `hrc-service status --watch --json` (a child process)
// seeing a heartbeat that the test publishes, then LOST once the test deletes its writer.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "child_process.hpp"
#include "cli_support.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc_idl/system.hpp"
#include "service_monitor.hpp"

using namespace std::chrono_literals;
using hrc::cli::ServiceMonitor;
using hrc::cli::testing::Child;
using hrc_system::msg::Health;
using hrc_system::msg::Heartbeat;
using hrc_system::msg::ServiceState;
namespace comm = hrc::comm;

namespace {

constexpr std::int64_t kS = 1'000'000'000;

Heartbeat heartbeat(std::uint64_t seq) {
  Heartbeat hb;
  hb.service_id[0] = 0xab;
  hb.service_id[15] = 0x01;
  hb.name = "cli-test-svc";
  hb.state = ServiceState::SERVICE_ACTIVE;
  hb.seq = seq;
  hb.uptime_s = static_cast<std::uint32_t>(seq / 10);
  return hb;
}

comm::SampleInfo at(std::int64_t t) {
  comm::SampleInfo i;
  i.source_timestamp_ns = t;
  return i;
}

TEST(ServiceMonitorTest, LostAfterThreePeriods) {
  ServiceMonitor m(2.0);
  m.on_heartbeat(heartbeat(1), at(100 * kS), 100 * kS);
  m.on_heartbeat(heartbeat(2), at(100 * kS + kS / 2), 100 * kS + kS / 2);  // period 0.5 s
  auto s = m.snapshot(101 * kS);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_FALSE(s[0].lost);
  EXPECT_DOUBLE_EQ(*s[0].period_s, 0.5);
  EXPECT_EQ(hrc::cli::display_state(s[0]), "ACTIVE");
  s = m.snapshot(102 * kS + kS / 10);
  EXPECT_TRUE(s[0].lost);
  EXPECT_EQ(hrc::cli::display_state(s[0]), "LOST");
}

TEST(ServiceMonitorTest, DefaultPeriodUntilTwoHeartbeats) {
  ServiceMonitor m(2.0);
  m.on_heartbeat(heartbeat(5), at(100 * kS), 100 * kS);
  EXPECT_FALSE(m.snapshot(105 * kS)[0].lost);
  EXPECT_TRUE(m.snapshot(107 * kS)[0].lost);
}

TEST(ServiceMonitorTest, WriterLostMarksServicesWithoutNewerHeartbeat) {
  ServiceMonitor m(2.0);
  m.on_heartbeat(heartbeat(1), at(100 * kS), 100 * kS);
  m.on_writer_lost(0, 100 * kS + kS / 10);  // no writer left: lost at once
  EXPECT_TRUE(m.snapshot(100 * kS + kS / 5)[0].lost);
  m.on_heartbeat(heartbeat(2), at(101 * kS), 101 * kS);  // it came back
  EXPECT_FALSE(m.snapshot(101 * kS + kS / 10)[0].lost);
  m.on_writer_lost(3, 101 * kS + kS / 5);  // others alive: lost after 1.5 periods without a heartbeat
  EXPECT_FALSE(m.snapshot(101 * kS + kS / 2)[0].lost);
  EXPECT_TRUE(m.snapshot(102 * kS + 3 * kS / 4)[0].lost);
}

TEST(ServiceMonitorTest, TheServiceWhoseWriterWasLostIsLostAtOnceAndNoOtherIs) {
  ServiceMonitor m(2.0);
  auto a = heartbeat(1), b = heartbeat(1);
  b.service_id[15] = 0x02;
  b.name = "cli-test-svc-b";
  comm::SampleInfo ia = at(100 * kS), ib = at(100 * kS);
  ia.publication[0] = 0xa;
  ib.publication[0] = 0xb;
  m.on_heartbeat(a, ia, 100 * kS);
  m.on_heartbeat(b, ib, 100 * kS);
  m.on_writer_lost(1, 100 * kS + kS / 10, ib.publication);  // b's process was killed
  auto s = m.snapshot(100 * kS + kS / 5);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_FALSE(s[0].lost) << s[0].name;
  EXPECT_TRUE(s[1].lost) << s[1].name << " at once, not 3 periods later";
  // Silent for 2 s more (a slow heartbeat): a is still not lost, as no writer of its was.
  EXPECT_FALSE(m.snapshot(102 * kS)[0].lost);
  // b beats again (its writer came back): not lost.
  m.on_heartbeat(b, at(102 * kS), 102 * kS);
  EXPECT_FALSE(m.snapshot(102 * kS)[1].lost);
}

TEST(ServiceMonitorTest, TheProcessAndItsRestartsAreShown) {
  ServiceMonitor m(2.0);
  auto hb = heartbeat(7);
  hb.incarnation = 11;
  hb.pid = 4711;
  hb.host = "cell-pc";
  hb.started_ns = 1'766'361'600 * kS;  // 2025-12-22T00:00:00Z
  m.on_heartbeat(hb, at(100 * kS), 100 * kS);
  hb.seq = 8;
  m.on_heartbeat(hb, at(100 * kS + kS / 2), 100 * kS + kS / 2);
  EXPECT_EQ(m.snapshot(101 * kS)[0].restarts, 0u);
  EXPECT_TRUE(m.snapshot(101 * kS)[0].period_s);
  hb.seq = 1;  // a new process: its seq starts again
  hb.incarnation = 12;
  hb.pid = 4800;
  m.on_heartbeat(hb, at(103 * kS), 103 * kS);
  const auto s = m.snapshot(103 * kS);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].restarts, 1u);
  EXPECT_FALSE(s[0].period_s) << "not estimated across two processes";
  const auto j = hrc::cli::to_json(s[0]);
  EXPECT_EQ(j["pid"], 4800);
  EXPECT_EQ(j["host"], "cell-pc");
  EXPECT_EQ(j["started"], "2025-12-22T00:00:00.000Z");
  EXPECT_EQ(j["restarts"], 1);
  EXPECT_NE(hrc::cli::format_table(s, false).find("4800@cell-pc"), std::string::npos) << hrc::cli::format_table(s, false);
}

/// A heartbeat of process `pid` (incarnation = pid) started at `started_s`.
Heartbeat process_beat(std::uint32_t pid, std::int64_t started_s, std::uint64_t seq,
                       ServiceState state = ServiceState::SERVICE_ACTIVE) {
  auto hb = heartbeat(seq);
  hb.incarnation = pid;
  hb.pid = pid;
  hb.host = pid == 4711 ? "cell-pc" : "cell-pc-2";
  hb.started_ns = started_s * kS;
  hb.state = state;
  return hb;
}

TEST(ServiceMonitorTest, ASecondProcessUnderTheNameIsShownAsATwinNotARestart) {
  ServiceMonitor m(2.0);
  const std::int64_t t0 = 100 * kS;
  m.on_heartbeat(process_beat(4711, 50, 1), at(t0), t0);
  m.on_heartbeat(process_beat(4711, 50, 2), at(t0 + kS / 2), t0 + kS / 2);  // period 0.5 s
  // Started later, it announces itself once (INACTIVE) and looks for a twin; the first goes on.
  m.on_heartbeat(process_beat(4800, 99, 1, ServiceState::SERVICE_INACTIVE), at(t0 + 6 * kS / 10), t0 + 6 * kS / 10);
  m.on_heartbeat(process_beat(4711, 50, 3), at(t0 + kS), t0 + kS);
  auto s = m.snapshot(t0 + kS);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].pid, 4711u);
  EXPECT_EQ(hrc::cli::display_state(s[0]), "ACTIVE");
  EXPECT_EQ(s[0].restarts, 0u);
  ASSERT_TRUE(s[0].twin);
  EXPECT_EQ(s[0].twin->pid, 4800u);
  const std::string table = hrc::cli::format_table(s, false);
  EXPECT_NE(table.find("  another process under this name: 4800@cell-pc-2, started 1970-01-01T00:01:39.000Z, "
                       "INACTIVE (the later one: it stops by itself)"),
            std::string::npos) << table;
  const auto j = hrc::cli::to_json(s[0]);
  EXPECT_EQ(j["pid"], 4711);
  EXPECT_EQ(j["twin"]["pid"], 4800);
  EXPECT_EQ(j["twin"]["host"], "cell-pc-2");
  EXPECT_EQ(j["twin"]["reported_state"], "SERVICE_INACTIVE");
  // Both send health to the same instance; each row shows its own process's.
  Health mine, theirs;
  mine.service_id = theirs.service_id = heartbeat(1).service_id;
  mine.incarnation = 4711;
  mine.samples_out = 100;
  theirs.incarnation = 4800;
  theirs.waiting_for = "the end of pid 4711 (standby)";
  m.on_health(mine);
  m.on_health(theirs);
  s = m.snapshot(t0 + kS);
  ASSERT_TRUE(s[0].health);
  EXPECT_EQ(s[0].health->samples_out, 100u) << "not the twin's health";
  EXPECT_EQ(s[0].health->waiting_for, "");
  // With service.standby it would wait instead, and says so.
  m.on_heartbeat(process_beat(4800, 99, 2, ServiceState::SERVICE_STANDBY), at(t0 + 11 * kS / 10), t0 + 11 * kS / 10);
  const std::string standby = hrc::cli::format_table(m.snapshot(t0 + 11 * kS / 10), false);
  EXPECT_NE(standby.find("4800@cell-pc-2, started 1970-01-01T00:01:39.000Z, STANDBY (a standby: it takes over when "
                         "this one ends)"),
            std::string::npos) << standby;
  // It stopped: silent for 3 periods, it is no longer shown, and nothing restarted.
  m.on_heartbeat(process_beat(4711, 50, 7), at(t0 + 3 * kS), t0 + 3 * kS);
  s = m.snapshot(t0 + 3 * kS);
  EXPECT_FALSE(s[0].twin);
  EXPECT_EQ(s[0].restarts, 0u);
  EXPECT_EQ(s[0].pid, 4711u);
  EXPECT_TRUE(s[0].period_s);
}

TEST(ServiceMonitorTest, WhenTheLaterProcessIsSeenFirstTheEarlierOneIsTheService) {
  ServiceMonitor m(2.0);
  const std::int64_t t0 = 100 * kS;
  m.on_heartbeat(process_beat(4800, 99, 1, ServiceState::SERVICE_INACTIVE), at(t0), t0);
  m.on_heartbeat(process_beat(4711, 50, 40), at(t0 + kS / 10), t0 + kS / 10);
  auto s = m.snapshot(t0 + kS / 10);
  EXPECT_EQ(s[0].pid, 4711u);
  EXPECT_EQ(s[0].seq, 40u);
  EXPECT_EQ(s[0].restarts, 0u);
  ASSERT_TRUE(s[0].twin);
  EXPECT_EQ(s[0].twin->pid, 4800u);
  // The later one found the first at its next check and stops with a last ERROR heartbeat.
  m.on_heartbeat(process_beat(4800, 99, 2, ServiceState::SERVICE_ERROR), at(t0 + kS / 5), t0 + kS / 5);
  s = m.snapshot(t0 + kS / 5);
  EXPECT_FALSE(s[0].twin);
  EXPECT_EQ(s[0].pid, 4711u);
  EXPECT_EQ(hrc::cli::display_state(s[0]), "ACTIVE");
  EXPECT_EQ(s[0].restarts, 0u);
}

TEST(ServiceMonitorTest, AProcessRestartedRightAfterAKillReplacesTheOldOneOnceThatIsSilent) {
  // Killed (no last heartbeat) and started again at once: the new one beats while the old one's
  // last heartbeat is younger than 3 periods. It is a restart once the old one was silent for 1.5
  // periods (0.75 s here) while the new one beats, or at once when a heartbeat writer was lost.
  for (const bool writer_lost : {false, true}) {
    ServiceMonitor m(2.0);
    const std::int64_t t0 = 100 * kS;
    m.on_heartbeat(process_beat(4711, 50, 1), at(t0), t0);
    m.on_heartbeat(process_beat(4711, 50, 2), at(t0 + kS / 2), t0 + kS / 2);
    if (writer_lost) m.on_writer_lost(1, t0 + 6 * kS / 10);
    m.on_heartbeat(process_beat(4800, 100, 1), at(t0 + 7 * kS / 10), t0 + 7 * kS / 10);
    auto s = m.snapshot(t0 + 7 * kS / 10);
    if (writer_lost) {
      EXPECT_EQ(s[0].pid, 4800u);
      EXPECT_EQ(s[0].restarts, 1u);
      EXPECT_FALSE(s[0].twin);
      continue;
    }
    EXPECT_EQ(s[0].pid, 4711u) << "0.2 s after its last heartbeat the old one may still be alive";
    ASSERT_TRUE(s[0].twin);
    m.on_heartbeat(process_beat(4800, 100, 2), at(t0 + 12 * kS / 10), t0 + 12 * kS / 10);
    s = m.snapshot(t0 + 12 * kS / 10);
    EXPECT_EQ(s[0].pid, 4711u);
    s = m.snapshot(t0 + 13 * kS / 10);
    EXPECT_EQ(s[0].pid, 4800u);
    EXPECT_EQ(s[0].restarts, 1u);
    EXPECT_FALSE(s[0].twin);
    EXPECT_FALSE(s[0].lost);
    m.on_heartbeat(process_beat(4800, 100, 3), at(t0 + 17 * kS / 10), t0 + 17 * kS / 10);
    s = m.snapshot(t0 + 17 * kS / 10);
    EXPECT_EQ(s[0].pid, 4800u);
    EXPECT_EQ(s[0].restarts, 1u) << "counted once";
  }
}

TEST(ServiceMonitorTest, JsonAndTableCarryHealth) {
  ServiceMonitor m(2.0);
  m.on_heartbeat(heartbeat(1), at(100 * kS), 100 * kS);
  Health h;
  h.service_id = heartbeat(1).service_id;
  h.samples_in = 42;
  h.error_count = 2;
  h.last_error = "camera timeout";
  m.on_health(h);
  const auto s = m.snapshot(100 * kS);
  const auto j = hrc::cli::to_json(s[0]);
  EXPECT_EQ(j["samples_in"], 42);
  EXPECT_EQ(j["errors"], 2);
  EXPECT_EQ(j["last_error"], "camera timeout");
  EXPECT_EQ(j["service_id"], "ab000000000000000000000000000001");
  const std::string table = hrc::cli::format_table(s, true);
  EXPECT_NE(table.find("cli-test-svc"), std::string::npos);
  EXPECT_NE(table.find("camera timeout"), std::string::npos);
  EXPECT_EQ(table.find("waiting for"), std::string::npos) << "an ACTIVE service waits for nothing\n" << table;
}

TEST(ServiceMonitorTest, AnInactiveServiceShowsWhatItWaitsFor) {
  ServiceMonitor m(2.0);
  auto hb = heartbeat(1);
  hb.state = ServiceState::SERVICE_INACTIVE;
  m.on_heartbeat(hb, at(100 * kS), 100 * kS);
  Health h;
  h.service_id = hb.service_id;
  h.state = hb.state;
  h.waiting_for = "a writer on robot/wrench";
  m.on_health(h);
  const auto s = m.snapshot(100 * kS);
  const std::string table = hrc::cli::format_table(s, false);
  EXPECT_NE(table.find("INACTIVE"), std::string::npos) << table;
  EXPECT_NE(table.find("\n  waiting for a writer on robot/wrench\n"), std::string::npos) << table;
  EXPECT_EQ(hrc::cli::to_json(s[0])["waiting_for"], "a writer on robot/wrench");
  // Lost, it waits for nothing any more.
  EXPECT_EQ(hrc::cli::format_table(m.snapshot(110 * kS), false).find("waiting for"), std::string::npos);
}

/// The entry of cli-test-svc in one --json line of `status --watch`, if present.
std::optional<nlohmann::json> entry(const std::string& line) {
  for (const auto& s : nlohmann::json::parse(line)) {
    if (s["name"] == "cli-test-svc") return s;
  }
  return std::nullopt;
}

TEST(CliServiceTest, StatusShowsHeartbeatThenLostAfterWriterDeleted) {
  hrc::cli::testing::use_unique_domain();
  auto cfg = comm::config_from_environment().value();
  cfg.name = "test_cli_service";
  auto part = comm::Participant::create(cfg).value();
  std::optional<comm::Publisher<Heartbeat>> hb_pub =
      part->create_publisher<Heartbeat>("system/heartbeat", comm::qos::state_latched()).value();
  auto health_pub = part->create_publisher<Health>("system/health", comm::qos::state_latched()).value();
  Health h;
  h.service_id = heartbeat(0).service_id;
  h.name = "cli-test-svc";
  h.samples_out = 9;
  ASSERT_TRUE(health_pub.publish(h));
  std::atomic<bool> stop{false};
  std::mutex m;
  std::thread beat([&] {
    for (std::uint64_t seq = 1; !stop; ++seq) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (!hb_pub) break;
        (void)hb_pub->publish(heartbeat(seq));
      }
      std::this_thread::sleep_for(100ms);
    }
  });
  Child status({HRC_SERVICE_EXE, "status", "--json", "--watch", "--timeout-ms", "0", "--interval-ms", "100",
                "--count", "400"});
  ASSERT_TRUE(status.started());
  std::optional<nlohmann::json> seen;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!seen && std::chrono::steady_clock::now() < end) {
    auto line = status.read_line(5s);
    if (!line) break;
    if (auto e = entry(*line); e && (*e)["state"] == "ACTIVE" && (*e)["seq"].get<std::uint64_t>() >= 2) seen = e;
  }
  ASSERT_TRUE(seen) << "no ACTIVE heartbeat of cli-test-svc in the output";
  EXPECT_EQ((*seen)["samples_out"], 9);
  EXPECT_FALSE((*seen)["lost"].get<bool>());

  {
    std::lock_guard<std::mutex> lock(m);
    hb_pub.reset();  // delete the writer
  }
  stop = true;
  beat.join();
  bool lost = false;
  const auto end2 = std::chrono::steady_clock::now() + 15s;
  while (!lost && std::chrono::steady_clock::now() < end2) {
    auto line = status.read_line(5s);
    if (!line) break;
    if (auto e = entry(*line)) lost = (*e)["state"] == "LOST";
  }
  EXPECT_TRUE(lost);
  status.terminate();
  EXPECT_EQ(status.wait(5s), 0);
}

}  // namespace
