#pragma once
// hrc::comm::Qos -> Fast DDS QoS, in one place.
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "hrc/comm/qos.hpp"

namespace hrc::comm::detail::fastdds {

eprosima::fastdds::dds::DataWriterQos to_writer_qos(const Qos& q, eprosima::fastdds::dds::DataWriterQos base);
eprosima::fastdds::dds::DataReaderQos to_reader_qos(const Qos& q, eprosima::fastdds::dds::DataReaderQos base);

}  // namespace hrc::comm::detail::fastdds
