// A minimal service for the service-base tests: publishes a counter on "example/count" every tick and
// becomes ready only when a reader of that topic is matched.
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/bench.hpp"

namespace {

class ExampleNode : public hrc::service::ServiceNode {
 public:
  ExampleNode() : ServiceNode("example") {}
  CallbackReturn on_configure(hrc::config::Reader& cfg) override {
    cfg.read("example.payload_bytes", payload_, std::size_t{0}, std::size_t{4096});
    cfg.read("example.fail_activate", fail_activate_);
    cfg.read("example.fail_at_count", fail_at_, std::uint64_t{0}, std::uint64_t{1000});
    return CallbackReturn::Success;
  }
  CallbackReturn on_activate() override {
    if (fail_activate_) return CallbackReturn::Failure;
    auto p = participant().create_publisher<hrc_bench::msg::Blob>("example/count", hrc::comm::qos::event());
    if (!p) return CallbackReturn::Error;
    pub_.emplace(std::move(p).value());
    require("a reader on example/count", [this] { return pub_->matched_count() > 0; });
    return CallbackReturn::Success;
  }
  void on_tick() override {
    hrc_bench::msg::Blob b;
    b.seq = ++seq_;
    b.payload.assign(payload_, 0);
    if (pub_->publish(b)) count_out();
    if (seq_ == fail_at_) fail("example fault at count " + std::to_string(seq_));
  }

 private:
  std::size_t payload_{8};
  bool fail_activate_{false};
  std::uint64_t fail_at_{0};  // 0 = never
  std::uint64_t seq_{0};
  std::optional<hrc::comm::Publisher<hrc_bench::msg::Blob>> pub_;
};

}  // namespace

int main(int argc, char** argv) { return hrc::service::run(argc, argv, std::make_unique<ExampleNode>()); }
