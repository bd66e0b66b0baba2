#pragma once
// Motion-capture service: publishes the operator's head and hands (9-D) as MotionFrame at 90 Hz.
// The adapter here replays a recorded take (CSV, see services/collaboration) or a generated
// GhostAR-protocol take; a live tracker adapter would publish the same topic.
#include <chrono>
#include <optional>
#include <string>

#include "core/replay.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/perception.hpp"

namespace hrc::mocap {

class MocapNode : public service::ServiceNode {
 public:
  MocapNode() : ServiceNode("mocap") {}
  CallbackReturn on_configure(config::Reader& cfg) override;
  CallbackReturn on_activate() override;
  void on_tick() override;

 private:
  std::string take_;       ///< CSV take to replay; empty: a generated take
  std::string frame_id_{"cell"};
  double rate_hz_{90.0};
  bool loop_{true};
  std::uint64_t seed_{1};
  std::optional<Replay> replay_;
  std::optional<comm::Publisher<hrc_perception::msg::MotionFrame>> pub_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace hrc::mocap
