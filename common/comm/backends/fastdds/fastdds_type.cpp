#include "fastdds_type.hpp"

#include <cstring>
#include <fastrtps/utils/md5.h>

namespace hrc::comm::detail::fastdds {
namespace {

// Payloads are padded to a multiple of 4 and the pad count is recorded in the encapsulation options
// (XTypes 1.3 7.6.3.1.2), as Cyclone DDS does: Cyclone 0.10 silently drops a fragmented sample whose
// size is not a multiple of 4 (found by the interop matrix: JointTrajectory at its bounds).
std::size_t padded(std::size_t size) { return (size + 3) & ~std::size_t{3}; }

}  // namespace

std::size_t payload_size(const TypeOps& ops, const void* sample) { return padded(ops.serialized_size(sample)); }

HrcTopicDataType::HrcTopicDataType(const TypeOps& ops) : ops_(ops) {
  setName(std::string(ops.type_name).c_str());
  m_typeSize = 4096;  // initial payload size; payloads grow on demand (PREALLOCATED_WITH_REALLOC)
  m_isGetKeyDefined = ops.keyed;
  auto_fill_type_object(false);       // no TypeObject / TypeInformation: breaks Cyclone 0.10 (DDS-INTEROP §1.3)
  auto_fill_type_information(false);
}

// Serializes straight into the payload Fast DDS reserved from getSerializedSizeProvider(): no copy.
bool HrcTopicDataType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  try {
    const std::size_t need = payload_size(ops_, data);
    if (payload->max_size < need) payload->reserve(static_cast<uint32_t>(need));
    const std::size_t size = ops_.serialize_into(data, payload->data, payload->max_size);
    const std::size_t pad = padded(size) - size;
    std::memset(payload->data + size, 0, pad);
    payload->data[3] = static_cast<eprosima::fastrtps::rtps::octet>(pad);
    payload->length = static_cast<uint32_t>(size + pad);
    payload->encapsulation = CDR_LE;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool HrcTopicDataType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  try {
    ops_.deserialize(data, payload->data, payload->length);
    return true;
  } catch (const std::exception&) {
    return false;  // malformed sample: Fast DDS drops it
  }
}

std::function<uint32_t()> HrcTopicDataType::getSerializedSizeProvider(void* data) {
  return [this, data]() -> uint32_t {
    try {
      return static_cast<uint32_t>(payload_size(ops_, data));
    } catch (const std::exception&) {
      return 4;
    }
  };
}

void* HrcTopicDataType::createData() { return ops_.create(); }
void HrcTopicDataType::deleteData(void* data) { ops_.destroy(data); }

bool HrcTopicDataType::getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) {
  if (!ops_.keyed) return false;
  const auto key = ops_.key_hash(data);
  if (force_md5 || ops_.max_key_size > 16) {
    ::MD5 md5;
    md5.update(key.data(), static_cast<unsigned int>(ops_.max_key_size));
    md5.finalize();
    for (std::size_t i = 0; i < 16; ++i) handle->value[i] = md5.digest[i];
  } else {
    for (std::size_t i = 0; i < 16; ++i) handle->value[i] = key[i];
  }
  return true;
}

}  // namespace hrc::comm::detail::fastdds
