// Independent wire check against Cyclone DDS 0.10: for every topic type in every sample shape, Cyclone's
// XCDR1 validator (dds_stream_normalize_data, what a Cyclone reader runs on received data) accepts our
// bytes and consumes all of them; Cyclone then decodes them into idlc's C type and re-encodes them to the
// same bytes.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "hrc/comm/type_support.hpp"
#include "hrc_idl/all_samples.hpp"
#include "hrc_idl/all_types.hpp"

// idlc's C headers (hrc_robot_msg_JointState, ...); no clash with our C++ names.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "bench.h"
#include "collaboration.h"
#include "common.h"
#include "perception.h"
#include "planning.h"
#include "robot.h"
#include "system.h"

using hrc::comm::to_cdr;
using hrc::comm::TypeSupport;
using hrc::idl::testing::make_sample;
using hrc::idl::testing::SampleShape;

namespace {

constexpr std::uint32_t kXcdr1 = 1;

template <class T>
void check_cyclone(const dds_topic_descriptor_t& desc) {
  SCOPED_TRACE(std::string(TypeSupport<T>::idl_name));
  EXPECT_EQ(std::string(desc.m_typename), std::string(TypeSupport<T>::idl_name));
  for (auto shape : {SampleShape::Empty, SampleShape::Typical, SampleShape::MaxBound}) {
    SCOPED_TRACE(static_cast<int>(shape));
    const std::vector<std::uint8_t> full = to_cdr(make_sample<T>(shape));
    std::vector<char> body(full.begin() + 4, full.end());
    const std::vector<char> original = body;
    std::uint32_t consumed = 0;
    const auto size = static_cast<std::uint32_t>(body.size());
    ASSERT_NE(dds_stream_normalize_data(body.data(), &consumed, size, false, kXcdr1, desc.m_ops), nullptr);
    EXPECT_EQ(consumed, size);

    auto storage = std::make_unique<std::max_align_t[]>(desc.m_size / sizeof(std::max_align_t) + 1);
    void* sample = storage.get();
    std::memset(sample, 0, desc.m_size);
    dds_istream_t is;
    dds_istream_init(&is, size, body.data(), kXcdr1);
    dds_stream_read(&is, static_cast<char*>(sample), desc.m_ops);
    dds_ostream_t os;
    dds_ostream_init(&os, 0, kXcdr1);
    dds_stream_write(&os, static_cast<const char*>(sample), desc.m_ops);
    const std::vector<char> again(os.m_buffer, os.m_buffer + os.m_index);
    EXPECT_EQ(again, original);
    dds_ostream_fini(&os);
    dds_istream_fini(&is);
    dds_stream_free_sample(sample, desc.m_ops);
  }
}

}  // namespace

TEST(CycloneWire, CycloneAcceptsAndReencodesEveryTopicType) {
#define HRC_CHECK_CYCLONE(T, NS, NAME, C) check_cyclone<T>(C##_desc);
  HRC_IDL_FOR_EACH_TOPIC_TYPE_EX(HRC_CHECK_CYCLONE)
#undef HRC_CHECK_CYCLONE
}

TEST(CycloneWire, CycloneRejectsTruncatedBytes) {
  const auto full = to_cdr(make_sample<hrc_robot::msg::JointState>(SampleShape::Typical));
  std::vector<char> body(full.begin() + 4, full.end() - 1);
  std::uint32_t consumed = 0;
  EXPECT_EQ(dds_stream_normalize_data(body.data(), &consumed, static_cast<std::uint32_t>(body.size()), false,
                                      kXcdr1, hrc_robot_msg_JointState_desc.m_ops),
            nullptr);
}
