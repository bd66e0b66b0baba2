#pragma once
// A Fast DDS TopicDataType that carries the XCDR1 bytes of an hrc type (no fastddsgen code involved).
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "hrc/comm/detail/type_ops.hpp"

namespace hrc::comm::detail::fastdds {

/// Bytes of the payload of `sample` (encapsulation header and padding included), computed without
/// serializing. Throws cdr::Error on a bound violation.
std::size_t payload_size(const TypeOps& ops, const void* sample);

class HrcTopicDataType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit HrcTopicDataType(const TypeOps& ops);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;

 private:
  const TypeOps& ops_;
};

}  // namespace hrc::comm::detail::fastdds
