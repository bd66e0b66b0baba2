// QoS values -> vendor QoS, checked field by field on both vendors' QoS objects.
#include <gtest/gtest.h>

#include "../../backends/cyclonedds/cyclone_qos.hpp"
#include "../../backends/fastdds/fastdds_qos.hpp"
#include "hrc/comm/qos_profiles.hpp"

namespace {

using namespace std::chrono_literals;
namespace q = hrc::comm::qos;
namespace fdds = eprosima::fastdds::dds;

TEST(QosProfiles, IntentDefaults) {
  EXPECT_EQ(q::sensor_stream().reliability, hrc::comm::Reliability::BestEffort);
  EXPECT_EQ(q::sensor_stream().depth, 5);
  EXPECT_EQ(q::state_latched().durability, hrc::comm::Durability::TransientLocal);
  EXPECT_EQ(q::state_latched().reliability, hrc::comm::Reliability::Reliable);
  EXPECT_EQ(q::command().deadline, std::chrono::nanoseconds(200ms));
  EXPECT_EQ(q::event().reliability, hrc::comm::Reliability::Reliable);
  for (const auto& p : {q::sensor_stream(), q::state_latched(), q::command(), q::event()}) {
    EXPECT_EQ(p.liveliness_lease, std::chrono::nanoseconds(q::kDefaultLease));
  }
  const auto b = hrc::comm::Qos::keep_last(3).best_effort().transient_local().with_deadline(1s);
  EXPECT_EQ(b.depth, 3);
  EXPECT_EQ(b.deadline, std::chrono::nanoseconds(1s));
}

TEST(QosMapping, CycloneStateLatched) {
  const auto vq = hrc::comm::detail::cyclonedds::to_vendor_qos(q::state_latched(5), true);
  dds_reliability_kind_t rk;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(vq.get(), &rk, &blocking));
  EXPECT_EQ(rk, DDS_RELIABILITY_RELIABLE);
  dds_durability_kind_t dk;
  ASSERT_TRUE(dds_qget_durability(vq.get(), &dk));
  EXPECT_EQ(dk, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t hk;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(vq.get(), &hk, &depth));
  EXPECT_EQ(depth, 5);
  // Late joiners are served from durability_service history: it must carry the same depth.
  dds_duration_t cleanup;
  int32_t ds_depth, ms, mi, mspi;
  ASSERT_TRUE(dds_qget_durability_service(vq.get(), &cleanup, &hk, &ds_depth, &ms, &mi, &mspi));
  EXPECT_EQ(ds_depth, 5);
  bool autodispose = true;
  ASSERT_TRUE(dds_qget_writer_data_lifecycle(vq.get(), &autodispose));
  EXPECT_FALSE(autodispose);
  uint32_t n = 0;
  dds_data_representation_id_t* reps = nullptr;
  ASSERT_TRUE(dds_qget_data_representation(vq.get(), &n, &reps));
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(reps[0], DDS_DATA_REPRESENTATION_XCDR1);
  dds_free(reps);
  dds_liveliness_kind_t lk;
  dds_duration_t lease;
  ASSERT_TRUE(dds_qget_liveliness(vq.get(), &lk, &lease));
  EXPECT_EQ(lease, DDS_MSECS(500));
}

TEST(QosMapping, CycloneCommandDeadlineAndBestEffort) {
  auto vq = hrc::comm::detail::cyclonedds::to_vendor_qos(q::command(150ms), false);
  dds_duration_t d;
  ASSERT_TRUE(dds_qget_deadline(vq.get(), &d));
  EXPECT_EQ(d, DDS_MSECS(150));
  vq = hrc::comm::detail::cyclonedds::to_vendor_qos(q::sensor_stream(), false);
  dds_reliability_kind_t rk;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(vq.get(), &rk, &blocking));
  EXPECT_EQ(rk, DDS_RELIABILITY_BEST_EFFORT);
}

TEST(QosMapping, FastWriterStateLatched) {
  const auto w = hrc::comm::detail::fastdds::to_writer_qos(q::state_latched(5), fdds::DataWriterQos());
  EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 5);
  // Reliable writers assert liveliness by topic, so that hrc can send a heartbeat on demand.
  EXPECT_EQ(w.liveliness().kind, fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
  EXPECT_EQ(w.liveliness().lease_duration, eprosima::fastrtps::Duration_t(0, 500'000'000));
  const auto be = hrc::comm::detail::fastdds::to_writer_qos(q::sensor_stream(), fdds::DataWriterQos());
  EXPECT_EQ(be.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  // Announce at lease / 3, and heartbeat at 100 ms so late Cyclone readers get history quickly.
  EXPECT_LT(w.liveliness().announcement_period, w.liveliness().lease_duration);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod, eprosima::fastrtps::Duration_t(0, 100'000'000));
  EXPECT_FALSE(w.writer_data_lifecycle().autodispose_unregistered_instances);
}

TEST(QosMapping, FastReaderCommand) {
  const auto r = hrc::comm::detail::fastdds::to_reader_qos(q::command(250ms), fdds::DataReaderQos());
  EXPECT_EQ(r.deadline().period, eprosima::fastrtps::Duration_t(0, 250'000'000));
  EXPECT_EQ(r.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  const auto s = hrc::comm::detail::fastdds::to_reader_qos(q::sensor_stream(), fdds::DataReaderQos());
  EXPECT_EQ(s.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
}

}  // namespace
