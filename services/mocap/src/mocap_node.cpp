#include "mocap_node.hpp"

#include "core/take_generator.hpp"
#include "core/take_io.hpp"
#include "hrc/comm/qos_profiles.hpp"

namespace hrc::mocap {
namespace {

// An untracked frame of the take (nine empty cells) is sent as a tracker sends a lost point:
// position 0 and confidence 0.
void set_point(hrc_perception::msg::TrackedPoint& p, const collaboration::Vec9& v, int i) {
  const bool tracked = v.allFinite();
  p.position.x = tracked ? v[3 * i] : 0.0;
  p.position.y = tracked ? v[3 * i + 1] : 0.0;
  p.position.z = tracked ? v[3 * i + 2] : 0.0;
  p.confidence = tracked ? 1.0f : 0.0f;
}

}  // namespace

service::CallbackReturn MocapNode::on_configure(config::Reader& cfg) {
  cfg.read("mocap.take", take_);
  cfg.read("mocap.rate_hz", rate_hz_, 1.0, 500.0);
  cfg.read("mocap.loop", loop_);
  cfg.read("mocap.frame_id", frame_id_);
  cfg.read("mocap.seed", seed_, std::uint64_t{0}, std::uint64_t{1} << 40);
  collaboration::MotionClip clip;
  if (!take_.empty()) {
    auto c = collaboration::read_take_csv(take_);
    if (!c) {
      cfg.fail("mocap.take", "cannot be replayed: " + c.error().message);
      return CallbackReturn::Failure;
    }
    clip = std::move(c).value();
  } else {
    collaboration::GeneratorConfig g;
    g.users = 1;
    g.takes_per_user = 2;
    g.seed = seed_;
    auto takes = collaboration::generate_takes(g);
    if (!takes) return CallbackReturn::Error;
    clip = takes.value().front().front().clip;
  }
  auto resampled = collaboration::resample(clip, rate_hz_);
  if (!resampled) {
    cfg.fail("mocap.take", resampled.error().message);
    return CallbackReturn::Failure;
  }
  replay_.emplace(std::move(resampled).value(), loop_);
  set_tick_hz(rate_hz_);
  HRC_LOG_INFO(log(), "replaying {} ({:.1f} s at {} Hz{})", take_.empty() ? "a generated take" : take_,
               replay_->duration_s(), rate_hz_, loop_ ? ", looping" : "");
  return CallbackReturn::Success;
}

service::CallbackReturn MocapNode::on_activate() {
  auto p = participant().create_publisher<hrc_perception::msg::MotionFrame>("perception/motion_frame",
                                                                           comm::qos::sensor_stream());
  if (!p) {
    report_error(p.error().message);
    return CallbackReturn::Error;
  }
  pub_.emplace(std::move(p).value());
  start_ = std::chrono::steady_clock::now();
  return CallbackReturn::Success;
}

void MocapNode::on_tick() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const auto wall = std::chrono::system_clock::now().time_since_epoch();
  const auto wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wall).count();
  for (const auto& f : replay_->due(elapsed)) {
    hrc_perception::msg::MotionFrame m;
    // Stamp with the wall time at which the frame is due (the replay clock mapped onto now).
    const auto stamp = wall_ns - static_cast<std::int64_t>((elapsed - f.replay_time_s) * 1e9);
    m.header.stamp.sec = static_cast<std::int32_t>(stamp / 1'000'000'000);
    m.header.stamp.nanosec = static_cast<std::uint32_t>(stamp % 1'000'000'000);
    m.header.frame_id = frame_id_;
    m.header.source = name().substr(0, 64);
    m.frame_seq = f.seq;
    set_point(m.head, f.pose, 0);
    set_point(m.left_hand, f.pose, 1);
    set_point(m.right_hand, f.pose, 2);
    if (pub_->publish(m)) count_out();
    else count_dropped();
  }
}

}  // namespace hrc::mocap
