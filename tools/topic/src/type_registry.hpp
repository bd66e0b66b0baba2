#pragma once
/// @file type_registry.hpp
/// The topic types of hrc::idl (HRC_IDL_FOR_EACH_TOPIC_TYPE) behind a JSON interface, looked up by name:
/// what lets hrc-topic echo/pub a topic whose type is only known at run time.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "hrc/comm/participant.hpp"

namespace hrc::cli {

/// Receives each sample: its JSON (null when the subscription was made without JSON) and its info.
using JsonSink = std::function<void(const nlohmann::json* sample, const comm::SampleInfo& info)>;

/// A publisher of a run-time type: set() parses a JSON sample, publish() sends the last one set.
class JsonPublisher {
 public:
  virtual ~JsonPublisher() = default;
  /// Parses `sample`; the error names the field path and the expected type, range or enumerators.
  virtual std::optional<std::string> set(const nlohmann::json& sample) = 0;
  virtual Status publish() = 0;
  /// The sample as it will be sent, back in JSON (defaults filled in).
  virtual nlohmann::json current() const = 0;
  virtual std::int32_t matched_count() const = 0;
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;
};

/// One topic type.
struct TopicType {
  std::string_view idl_name;       ///< "hrc_robot::msg::JointState"
  std::string_view dds_type_name;  ///< "hrc_robot::msg::dds_::JointState_"
  /// Subscribes; the returned handle keeps the subscription alive.
  std::function<Result<std::shared_ptr<void>>(comm::Participant&, const std::string& topic, const comm::Qos&,
                                              bool want_json, JsonSink, comm::SubscriberListener)>
      subscribe;
  std::function<Result<std::unique_ptr<JsonPublisher>>(comm::Participant&, const std::string& topic,
                                                       const comm::Qos&)>
      advertise;
};

/// Every topic type, in IDL order.
const std::vector<TopicType>& topic_types();

/// Looks a type up by IDL name ("pkg::msg::T", also with a leading "::" or as "pkg/msg/T") or by DDS type
/// name ("pkg::msg::dds_::T_"); nullptr when unknown.
const TopicType* find_topic_type(std::string_view name);

/// A sample as one line of JSON (invalid UTF-8 in strings replaced by U+FFFD).
std::string json_line(const nlohmann::json& j);

}  // namespace hrc::cli
