#include "vision_node.hpp"

#include <cstdlib>

#include "hrc/comm/qos_profiles.hpp"
#include "hrc/ml/thresholds.hpp"

namespace hrc::vision {
namespace {

namespace msg = hrc_perception::msg;

double seconds(const hrc_common::msg::Time& t) { return t.sec + 1e-9 * t.nanosec; }

template <std::size_t N>
std::array<std::array<float, 3>, N> points(const std::array<msg::Landmark, N>& in) {
  std::array<std::array<float, 3>, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = {in[i].x, in[i].y, in[i].z};
  return out;
}

}  // namespace

std::filesystem::path resolve_model_dir(const std::string& configured, const std::string& name) {
  if (!configured.empty()) return configured;
  if (const char* d = std::getenv("HRC_MODEL_DIR"); d && *d) return std::filesystem::path(d) / name;
  return std::filesystem::path("models") / name;
}

GestureModel GestureModel::load(const std::filesystem::path& dir, std::size_t n, double w_min) {
  auto net = LandmarkNet::load(dir, "hrc-gesture-model");
  const auto meta = (dir / "meta.json").string();
  const auto& extra = net.spec().extra;
  const std::size_t k = net.spec().classes.size() + 1;  // + NONE
  if (!extra.contains("filter_cm")) {
    throw ModelError("model file '" + meta + "': field 'extra.filter_cm': expected a " + std::to_string(k) + " x " +
                     std::to_string(k) + " matrix, found nothing");
  }
  std::vector<std::vector<double>> cm;
  try {
    cm = extra.at("filter_cm").get<std::vector<std::vector<double>>>();
  } catch (const std::exception& e) {
    throw ModelError("model file '" + meta + "': field 'extra.filter_cm': expected a matrix of numbers, found " +
                     extra.at("filter_cm").dump());
  }
  bool square = cm.size() == k;
  for (const auto& row : cm) square = square && row.size() == k;
  if (!square) {
    throw ModelError("model file '" + meta + "': field 'extra.filter_cm': expected " + std::to_string(k) + " x " +
                     std::to_string(k) + " (classes + NONE), found " + std::to_string(cm.size()) + " rows");
  }
  return GestureModel(std::move(net), std::move(cm), n, w_min);
}

std::size_t GestureModel::classify(const HandLandmarks& normalised) const {
  const auto k = ml::apply_thresholds(net_.logits({normalised}).front(), net_.spec().thresholds);
  return k ? *k : none_class();
}

service::CallbackReturn VisionNode::on_configure(config::Reader& cfg) {
  cfg.read("hoi.enabled", cfg_.hoi.enabled);
  cfg.read("hoi.model", cfg_.hoi.model);
  cfg.read_choice("hoi.select", cfg_.hoi.select, {"pose", "handedness", "any"});
  cfg.read("hoi.min_confidence", cfg_.hoi.min_confidence, 0.0, 1.0);
  cfg.read("hoi.window", cfg_.hoi.window, std::size_t{1}, std::size_t{100});
  cfg.read("hoi.window_alpha", cfg_.hoi.window_alpha, 0.0, 1.0);
  cfg.read("hoi.reset_after_s", cfg_.hoi.reset_after_s, 0.0, 60.0);
  auto& g = cfg_.gesture;
  cfg.read("gesture.enabled", g.enabled);
  cfg.read("gesture.model", g.model);
  cfg.read("gesture.filter_n", g.filter_n, std::size_t{1}, std::size_t{200});
  cfg.read("gesture.w_min", g.w_min, 0.0, 1.0);
  cfg.read("gesture.require_pose", g.require_pose);
  cfg.read("gesture.box_ratio", g.constraints.box_ratio, 0.05f, 5.0f);
  cfg.read("gesture.chest_ratio", g.constraints.chest_ratio, 0.0f, 1.0f);
  cfg.read("vision.pose_max_age_s", cfg_.pose_max_age_s, 0.001, 10.0);
  cfg.read("vision.threads", cfg_.threads, 1, 16);
  if (!cfg_.hoi.enabled && !g.enabled) cfg.fail("hoi.enabled", "and gesture.enabled are both false: nothing to do");
  return CallbackReturn::Success;
}

bool VisionNode::load_models() {
  set_torch_threads(cfg_.threads);
  const auto try_load = [&](const char* what, const std::string& setting, const std::string& name, auto&& load) {
    const auto dir = resolve_model_dir(setting, name);
    try {
      load(dir);
      HRC_LOG_INFO(log(), "loaded {} model {}", what, dir.string());
      return true;
    } catch (const std::exception& e) {
      report_error(std::string(what) + " model unavailable (" + name + ".model = '" + dir.string() + "'): " + e.what());
      status_->dependency_unavailable = true;
      return false;
    }
  };
  bool ok = true;
  if (cfg_.hoi.enabled) {
    ok = try_load("grasped-object", cfg_.hoi.model, "hoi", [&](const auto& d) {
      grasp_track_.clear();  // the trackers refer to the classifier
      hoi_.emplace(GraspClassifier::load(d));
    });
    if (ok) {  // the thresholds are only right for the decision they were calibrated on
      if (const auto w = thresholds_window_mismatch(hoi_->net().spec(), cfg_.hoi.grasp_window())) HRC_LOG_WARN(log(), "{}", *w);
    }
  }
  if (cfg_.gesture.enabled) {
    ok = try_load("gesture", cfg_.gesture.model, "gesture", [&](const auto& d) {
      gestures_.emplace(GestureModel::load(d, cfg_.gesture.filter_n, cfg_.gesture.w_min));
      filters_ = {gestures_->make_filter(), gestures_->make_filter()};
      last_decision_ = {gestures_->none_class(), gestures_->none_class()};
    }) && ok;
  }
  return ok;
}

service::CallbackReturn VisionNode::on_activate() {
  if (!load_models()) return CallbackReturn::Failure;
  if (hoi_) {
    auto p = participant().create_publisher<msg::GraspedObject>("perception/grasped_object", comm::qos::state_latched());
    if (!p) {
      report_error(p.error().message);
      return CallbackReturn::Error;
    }
    grasp_pub_.emplace(std::move(p).value());
  }
  if (gestures_) {
    auto p = participant().create_publisher<msg::GestureEvent>("perception/gesture", comm::qos::event());
    if (!p) {
      report_error(p.error().message);
      return CallbackReturn::Error;
    }
    gesture_pub_.emplace(std::move(p).value());
  }
  auto ps = participant().create_subscriber<msg::PoseLandmarks>(
      "perception/pose_landmarks", comm::qos::sensor_stream(),
      [this](const msg::PoseLandmarks& m, const comm::SampleInfo&) { on_pose(m); });
  auto hs = participant().create_subscriber<msg::HandLandmarks>(
      "perception/hand_landmarks", comm::qos::sensor_stream(),
      [this](const msg::HandLandmarks& m, const comm::SampleInfo&) { on_hand(m); });
  if (!ps || !hs) {
    report_error(!ps ? ps.error().message : hs.error().message);
    return CallbackReturn::Error;
  }
  pose_sub_.emplace(std::move(ps).value());
  hand_sub_.emplace(std::move(hs).value());
  require("a writer on perception/hand_landmarks", [this] { return hand_sub_->matched_count() > 0; });
  return CallbackReturn::Success;
}

service::CallbackReturn VisionNode::on_deactivate() {
  hand_sub_.reset();
  pose_sub_.reset();
  return CallbackReturn::Success;
}

void VisionNode::on_pose(const msg::PoseLandmarks& m) {
  count_in();
  std::lock_guard<std::mutex> lock(mutex_);
  pose_ = points(m.landmarks);
  pose_time_ = seconds(m.header.stamp);
}

bool VisionNode::is_right(const HandLandmarks& image, msg::Handedness h, const PoseLandmarks* pose) const {
  if (pose) {
    RawFrame f;
    f.hands.push_back({"", image});
    f.pose = *pose;
    return select_right_hand(f).has_value();
  }
  return h != msg::Handedness::HANDEDNESS_LEFT;
}

void VisionNode::on_hand(const msg::HandLandmarks& m) {
  count_in();
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    const auto image = points(m.landmarks);
    const bool fresh = pose_ && std::abs(seconds(m.header.stamp) - pose_time_) <= cfg_.pose_max_age_s;
    const PoseLandmarks* pose = fresh ? &*pose_ : nullptr;
    const bool right = is_right(image, m.handedness, pose);
    const auto normalised = normalise_hand(image);
    if (hoi_) grasp(m, normalised, right, pose != nullptr);
    if (gestures_) gesture(m, normalised, right, pose);
  } catch (const std::exception& e) {
    count_dropped();
    report_error(std::string("hand frame dropped: ") + e.what());
  }
}

void VisionNode::grasp(const msg::HandLandmarks& m, const HandLandmarks& normalised, bool right, bool has_pose) {
  const auto& sel = cfg_.hoi.select;
  const bool take = sel == "any" || (sel == "handedness" && m.handedness == msg::Handedness::HANDEDNESS_RIGHT) ||
                    (sel == "pose" && has_pose && right);
  if (!take) return;
  if (grasp_track_.empty()) grasp_track_.assign(2, GraspTracker(*hoi_, cfg_.hoi.grasp_window()));
  auto& track = grasp_track_[right ? 1 : 0];
  // A hand that was out of sight (or a stream that went back in time) starts a new window, so its
  // first answers are not averaged with what it held before.
  const double t = seconds(m.header.stamp);
  double& last_t = grasp_last_t_[right ? 1 : 0];
  if (cfg_.hoi.reset_after_s > 0.0 && (t - last_t > cfg_.hoi.reset_after_s || t < last_t)) track.reset();
  last_t = t;
  auto r = track.push(normalised);
  if (r.object && r.confidence < cfg_.hoi.min_confidence) {
    r.object.reset();
    r.name = "none";
  }
  msg::GraspedObject out;
  out.header = m.header;
  out.header.source = name().substr(0, 64);
  out.hand = right ? msg::Handedness::HANDEDNESS_RIGHT : msg::Handedness::HANDEDNESS_LEFT;
  out.grasped = r.object.has_value();
  out.object_id = r.name.substr(0, 64);
  out.pose.orientation.w = 1.0;  // the object pose is not estimated
  out.confidence = static_cast<float>(r.confidence);
  if (grasp_pub_->publish(out)) count_out(); else count_dropped();
}

void VisionNode::gesture(const msg::HandLandmarks& m, const HandLandmarks& normalised, bool right,
                         const PoseLandmarks* pose) {
  // §3.1: classify only a hand held up, apart from the other hand and clear of the face.
  bool gated = pose ? check_constraints(*pose, right, cfg_.gesture.constraints).ok() : !cfg_.gesture.require_pose;
  const std::size_t cls = gated ? gestures_->classify(normalised) : gestures_->none_class();
  auto& filter = filters_[right ? 1 : 0];
  const auto probs = filter.push(cls);
  const std::size_t d = filter.decision();
  auto& last = last_decision_[right ? 1 : 0];
  if (d == last) return;
  last = d;
  if (d == gestures_->none_class()) return;  // only the onset of a gesture is an event
  msg::GestureEvent ev;
  ev.header = m.header;
  ev.header.source = name().substr(0, 64);
  ev.kind = msg::GestureKind::GESTURE_CUSTOM;
  ev.label = gestures_->classes()[d].substr(0, 64);
  ev.handedness = right ? msg::Handedness::HANDEDNESS_RIGHT : msg::Handedness::HANDEDNESS_LEFT;
  ev.confidence = static_cast<float>(probs[d]);
  ev.start = m.header.stamp;
  ev.end = m.header.stamp;
  if (gesture_pub_->publish(ev)) count_out(); else count_dropped();
  HRC_LOG_INFO(log(), "gesture {} ({} hand, confidence {:.2f})", ev.label, right ? "right" : "left", ev.confidence);
}

}  // namespace hrc::vision
