// The run-time registry of topic types: HRC_IDL_FOR_EACH_TOPIC_TYPE instantiates one entry per type.
#include "type_registry.hpp"

#include <utility>

#include "hrc_idl/all_json.hpp"
#include "hrc_idl/all_types.hpp"

namespace hrc::cli {
namespace {

template <class T>
class TypedJsonPublisher final : public JsonPublisher {
 public:
  explicit TypedJsonPublisher(comm::Publisher<T> pub) : pub_(std::move(pub)) {}
  std::optional<std::string> set(const nlohmann::json& sample) override {
    T v{};
    if (auto err = from_json_value(sample, v)) return err;
    if (auto bad = comm::TypeSupport<T>::validate(v)) return *bad;
    sample_ = std::move(v);
    return std::nullopt;
  }
  Status publish() override { return pub_.publish(sample_); }
  nlohmann::json current() const override { return to_json_value(sample_); }
  std::int32_t matched_count() const override { return pub_.matched_count(); }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return pub_.wait_for_acknowledgments(timeout);
  }

 private:
  comm::Publisher<T> pub_;
  T sample_{};
};

template <class T>
TopicType make_entry() {
  TopicType t;
  t.idl_name = comm::TypeSupport<T>::idl_name;
  t.dds_type_name = comm::TypeSupport<T>::dds_type_name;
  t.subscribe = [](comm::Participant& p, const std::string& topic, const comm::Qos& qos, bool want_json,
                   JsonSink sink, comm::SubscriberListener listener) -> Result<std::shared_ptr<void>> {
    auto cb = [want_json, sink = std::move(sink)](const T& msg, const comm::SampleInfo& info) {
      if (!want_json) return sink(nullptr, info);
      const nlohmann::json j = to_json_value(msg);
      sink(&j, info);
    };
    auto sub = p.create_subscriber<T>(topic, qos, std::move(cb), std::move(listener));
    if (!sub) return sub.error();
    return std::shared_ptr<void>(std::make_shared<comm::Subscriber<T>>(std::move(sub).value()));
  };
  t.advertise = [](comm::Participant& p, const std::string& topic,
                   const comm::Qos& qos) -> Result<std::unique_ptr<JsonPublisher>> {
    auto pub = p.create_publisher<T>(topic, qos);
    if (!pub) return pub.error();
    return std::unique_ptr<JsonPublisher>(std::make_unique<TypedJsonPublisher<T>>(std::move(pub).value()));
  };
  return t;
}

std::string normalise(std::string_view name) {
  std::string s(name);
  if (s.rfind("::", 0) == 0) s.erase(0, 2);
  for (std::size_t i = 0; (i = s.find('/', i)) != std::string::npos;) s.replace(i, 1, "::");
  return s;
}

}  // namespace

const std::vector<TopicType>& topic_types() {
#define HRC_CLI_ENTRY(T) make_entry<T>(),
  static const std::vector<TopicType> types{HRC_IDL_FOR_EACH_TOPIC_TYPE(HRC_CLI_ENTRY)};
#undef HRC_CLI_ENTRY
  return types;
}

const TopicType* find_topic_type(std::string_view name) {
  const std::string n = normalise(name);
  for (const auto& t : topic_types()) {
    if (n == t.idl_name || n == t.dds_type_name) return &t;
  }
  return nullptr;
}

std::string json_line(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

}  // namespace hrc::cli
