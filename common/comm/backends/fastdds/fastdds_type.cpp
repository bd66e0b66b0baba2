#include "fastdds_type.hpp"

#include <cstring>
#include <fastrtps/utils/md5.h>

namespace hrc::comm::detail::fastdds {
namespace {

// Fast DDS asks for the size and then serializes, on the same thread, for the same sample:
// serialize once into this buffer and copy it into the payload.
struct SerializeCache {
  const void* sample{nullptr};
  bool ahead{false};  // filled by serialize_ahead for `sample`: the size provider may use it as is
  std::vector<std::uint8_t> bytes;
};
thread_local SerializeCache t_cache;

const std::vector<std::uint8_t>& serialized(const TypeOps& ops, const void* sample, bool refresh) {
  if (refresh || t_cache.sample != sample) {
    t_cache.bytes.clear();
    ops.serialize(sample, t_cache.bytes);
    // Pad to a multiple of 4 and record the pad count in the encapsulation options (XTypes 1.3
    // 7.6.3.1.2), as Cyclone DDS does: Cyclone 0.10 silently drops a fragmented sample whose
    // size is not a multiple of 4 (found by the interop matrix: JointTrajectory at its bounds).
    const std::size_t pad = (4 - t_cache.bytes.size() % 4) % 4;
    t_cache.bytes.resize(t_cache.bytes.size() + pad, 0);
    t_cache.bytes[3] = static_cast<std::uint8_t>(pad);
    t_cache.sample = sample;
  }
  return t_cache.bytes;
}

}  // namespace

std::size_t serialize_ahead(const TypeOps& ops, const void* sample) {
  t_cache.sample = nullptr;
  const auto size = serialized(ops, sample, true).size();
  t_cache.ahead = true;
  return size;
}

void forget_serialized() {
  t_cache.sample = nullptr;
  t_cache.ahead = false;
}

HrcTopicDataType::HrcTopicDataType(const TypeOps& ops) : ops_(ops) {
  setName(std::string(ops.type_name).c_str());
  m_typeSize = 4096;  // initial payload size; payloads grow on demand (PREALLOCATED_WITH_REALLOC)
  m_isGetKeyDefined = ops.keyed;
  auto_fill_type_object(false);       // no TypeObject / TypeInformation: breaks Cyclone 0.10 (DDS-INTEROP §1.3)
  auto_fill_type_information(false);
}

bool HrcTopicDataType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  try {
    const auto& bytes = serialized(ops_, data, false);
    t_cache.sample = nullptr;  // the next write may reuse the same object with new contents
    t_cache.ahead = false;
    if (payload->max_size < bytes.size()) payload->reserve(static_cast<uint32_t>(bytes.size()));
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<uint32_t>(bytes.size());
    payload->encapsulation = CDR_LE;
    return true;
  } catch (const std::exception&) {
    t_cache.sample = nullptr;
    t_cache.ahead = false;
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
      return static_cast<uint32_t>(serialized(ops_, data, !(t_cache.ahead && t_cache.sample == data)).size());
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
