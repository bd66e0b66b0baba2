#pragma once
/// @file vision_node.hpp
/// hrc-vision: adapter between DDS and the landmark cores of src/core (hoi/, gesture/).
///
///   perception/hand_landmarks (HandLandmarks, sensor_stream) --+--> GraspClassifier --> perception/grasped_object
///   perception/pose_landmarks (PoseLandmarks, sensor_stream) --+--> §3.1 gating, logit thresholds,
///                                                                 Algorithm 1 filter --> perception/gesture
///
/// Models are loaded in on_activate; a missing or incompatible model is a missing dependency: the
/// node logs the core's message (file, field, expected, found) and main() exits with code 3.
#include <array>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "gesture/gesture_filter.hpp"
#include "gesture/hand_constraints.hpp"
#include "hoi/grasp_classifier.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/perception.hpp"

namespace hrc::vision {

/// Grasped-object settings (section `hoi`).
struct HoiConfig {
  bool enabled{true};
  std::string model;             ///< "": $HRC_MODEL_DIR/hoi, else models/hoi
  std::string select{"pose"};    ///< which hand: pose (nearer the pose's right hand), handedness (RIGHT), any
  double min_confidence{0.0};    ///< softmax below this reports "none" as well (on top of the logit thresholds)
  std::size_t window{1};         ///< GraspSmoother frames per hand side (1 = every frame on its own)
  double window_alpha{0.0};      ///< > 0: an exponential window with this alpha instead (window unused)
  [[nodiscard]] GraspWindow grasp_window() const {
    return window_alpha > 0.0 ? GraspWindow::exponential(window_alpha) : GraspWindow(window);
  }
  double reset_after_s{0.5};     ///< a hand side unseen this long (stamps) starts a new window; 0 = never
};

/// Gesture settings (section `gesture`).
struct GestureConfig {
  bool enabled{true};
  std::string model;             ///< "": $HRC_MODEL_DIR/gesture, else models/gesture
  std::size_t filter_n{10};      ///< Algorithm 1 buffer length N
  double w_min{0.3};             ///< Algorithm 1 weight of the oldest classification
  bool require_pose{true};       ///< §3.1 gating needs a pose; without one, frames count as NONE
  ConstraintConfig constraints;  ///< hand box and chest line
};

/// All node settings.
struct NodeConfig {
  HoiConfig hoi;
  GestureConfig gesture;
  double pose_max_age_s{0.5};    ///< a pose is used for a hand frame if their stamps differ by at most this
  int threads{1};                ///< libtorch intra-op threads
};

/// Shared with main(): set when the service could not start because a model is unusable.
struct StartupStatus {
  bool dependency_unavailable{false};
};

/// Resolves an empty model setting to $HRC_MODEL_DIR/<name>, else models/<name>.
[[nodiscard]] std::filesystem::path resolve_model_dir(const std::string& configured, const std::string& name);

/// The gesture model as the node runs it: logits -> thresholds -> filter, one filter per hand side.
class GestureModel {
 public:
  /// Loads a model written by `hrc-gesture train`; throws ModelError when extra.filter_cm is missing
  /// or does not match the classes.
  static GestureModel load(const std::filesystem::path& dir, std::size_t n, double w_min);
  /// Class index of a frame after the logit thresholds (none_class() when rejected).
  [[nodiscard]] std::size_t classify(const HandLandmarks& normalised) const;
  [[nodiscard]] std::size_t none_class() const { return net_.spec().classes.size(); }
  [[nodiscard]] const std::vector<std::string>& classes() const { return net_.spec().classes; }
  [[nodiscard]] GestureFilter make_filter() const { return GestureFilter(cm_, n_, w_min_); }

 private:
  GestureModel(LandmarkNet net, std::vector<std::vector<double>> cm, std::size_t n, double w_min)
      : net_(std::move(net)), cm_(std::move(cm)), n_(n), w_min_(w_min) {}
  LandmarkNet net_;
  std::vector<std::vector<double>> cm_;
  std::size_t n_;
  double w_min_;
};

class VisionNode : public service::ServiceNode {
 public:
  explicit VisionNode(std::shared_ptr<StartupStatus> status) : ServiceNode("vision"), status_(std::move(status)) {}
  CallbackReturn on_configure(config::Reader& cfg) override;
  CallbackReturn on_activate() override;
  CallbackReturn on_deactivate() override;

 private:
  bool load_models();
  void on_hand(const hrc_perception::msg::HandLandmarks& m);
  void on_pose(const hrc_perception::msg::PoseLandmarks& m);
  /// Right hand of the operator? (pose proximity when a fresh pose is known, else the handedness field)
  bool is_right(const HandLandmarks& image, hrc_perception::msg::Handedness h, const PoseLandmarks* pose) const;
  void grasp(const hrc_perception::msg::HandLandmarks& m, const HandLandmarks& normalised, bool right, bool has_pose);
  void gesture(const hrc_perception::msg::HandLandmarks& m, const HandLandmarks& normalised, bool right,
               const PoseLandmarks* pose);

  std::shared_ptr<StartupStatus> status_;
  NodeConfig cfg_;
  std::optional<GraspClassifier> hoi_;
  std::optional<GestureModel> gestures_;
  std::mutex mutex_;  ///< guards everything below (callbacks run on vendor threads)
  std::optional<PoseLandmarks> pose_;
  std::vector<GraspTracker> grasp_track_;  ///< [0] left, [1] right hand (hoi.window, input statistics)
  double grasp_last_t_[2]{-1e300, -1e300};   ///< stamp of each side's last classified frame, s
  double pose_time_{0.0};
  std::vector<GestureFilter> filters_;     ///< [0] left, [1] right
  std::array<std::size_t, 2> last_decision_{};
  std::optional<comm::Publisher<hrc_perception::msg::GraspedObject>> grasp_pub_;
  std::optional<comm::Publisher<hrc_perception::msg::GestureEvent>> gesture_pub_;
  std::optional<comm::Subscriber<hrc_perception::msg::HandLandmarks>> hand_sub_;
  std::optional<comm::Subscriber<hrc_perception::msg::PoseLandmarks>> pose_sub_;
};

}  // namespace hrc::vision
