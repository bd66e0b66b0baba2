// hrc-vision as a real process: tiny models trained here (grasping-patterns session 1, synthetic
// gestures), real landmark frames published over DDS, the service's outputs compared with the cores
// run in-process, the §3.1 gate, and exit code 3 naming the model when a model is missing or incompatible.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <vector>

#include "child_process.hpp"
#include "gesture/gesture_filter.hpp"
#include "gesture/gesture_synth.hpp"
#include "hoi/grasp_classifier.hpp"
#include "hoi/grasp_dataset.hpp"
#include "hrc/comm/participant.hpp"
#include "hrc/comm/qos_profiles.hpp"
#include "hrc/ml/thresholds.hpp"
#include "hrc/service/service_node.hpp"
#include "hrc_idl/perception.hpp"
#include "hrc_idl/system.hpp"

namespace {

namespace fs = std::filesystem;
namespace hv = hrc::vision;
namespace msg = hrc_perception::msg;
using namespace std::chrono_literals;
using hrc::testing::ChildProcess;

const std::vector<std::string> kObjects{"bottle", "cube", "plier", "screwdriver"};

std::optional<int> exit_status(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto rc = p.wait(timeout);
  while (p.read_line(200ms)) {
  }
  return rc;
}

/// A pose whose right-hand landmarks sit at the image centre (where normalised hands are), held up,
/// apart from the left hand; `face_on_hand` puts the face inside the hand box (fails the §3.1 gate).
hv::PoseLandmarks pose(bool face_on_hand) {
  hv::PoseLandmarks p{};
  for (std::size_t i = 0; i <= 10; ++i) p[i] = face_on_hand ? std::array<float, 3>{0.5f, 0.5f, 0} : std::array<float, 3>{0.5f, 0.2f, 0};
  p[11] = {0.65f, 0.6f, 0};
  p[12] = {0.35f, 0.6f, 0};
  for (std::size_t i : {15, 17, 19, 21}) p[i] = {0.9f, 0.9f, 0};
  for (std::size_t i : {16, 18, 20, 22}) p[i] = {0.5f, 0.5f, 0};
  p[23] = {0.6f, 1.0f, 0};
  p[24] = {0.4f, 1.0f, 0};
  return p;
}

struct VisionServiceTest : testing::Test {
  static inline fs::path dir;
  static inline std::vector<hv::HandLandmarks> grasp_frames;    // bottle, person joel, session 3 (not trained on)
  static inline std::vector<hv::HandLandmarks> gesture_frames;  // an unseen person holding L, then Y

  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("test_vision_service_" + std::to_string(::getpid()));
    hv::set_torch_threads(1);
    hv::LandmarkTrainConfig tc;
    tc.epochs = 4;
    tc.threads = 1;
    // Grasped objects: the 4-class protocol on session 1.
    const fs::path g = fs::path(HRC_SHARED_DATA_DIR) / "grasping-patterns";
    const auto set = hv::load_grasp_dir(g, kObjects, {}, {1});
    std::vector<std::size_t> y(set.label.begin(), set.label.end());
    hv::LandmarkNetSpec hs;
    hs.format = hv::kGraspModelFormat;
    hs.arch = "mlp";
    hs.classes = kObjects;
    auto hoi = hv::LandmarkNet::train(hs, set.x, y, tc);
    hoi.save(dir / "hoi");
    hoi.spec().thresholds.assign(kObjects.size(), 1e9f);  // rejects everything: "none"
    hoi.save(dir / "hoi_strict");
    hs.transform = "palm";  // untrained, but deterministic: enough to compare service and core
    hv::LandmarkNet::create(hs, 3).save(dir / "hoi_palm");
    hs.features = "xyz+dist";  // an ensemble of 3 (untrained, deterministic) palm + distance networks
    std::vector<hv::LandmarkNet> members;
    for (std::uint64_t seed = 4; seed < 7; ++seed) members.push_back(hv::LandmarkNet::create(hs, seed));
    auto ens = hv::LandmarkNet::combine(std::move(members));
    ens.save(dir / "hoi_ensemble");
    ens.save(dir / "hoi_ensemble_broken");
    fs::remove(dir / "hoi_ensemble_broken" / "member_1.pt");
    const auto frames = hv::load_preprocessed(g / "bottle_joel_3.json");
    grasp_frames.assign(frames.begin(), frames.begin() + 8);
    // Gestures: synthetic people; identity filter matrix (the filter then votes over the last N).
    hv::GestureSynth synth(1);
    const auto train = synth.frames({hv::Gesture::A, hv::Gesture::F, hv::Gesture::L, hv::Gesture::Y}, 100, 3);
    hv::LandmarkNetSpec gs;
    gs.format = "hrc-gesture-model";
    gs.arch = "mlp";
    gs.classes = {"A", "F", "L", "Y"};
    tc.rotate_deg = 0;
    auto gesture = hv::LandmarkNet::train(gs, train.frames, train.label, tc);
    gesture.save(dir / "gesture_no_cm");  // incompatible with the service: no extra.filter_cm
    std::vector<std::vector<double>> eye(5, std::vector<double>(5, 0.0));
    for (std::size_t i = 0; i < 5; ++i) eye[i][i] = 1.0;
    gesture.spec().extra = {{"filter_cm", eye}};
    gesture.save(dir / "gesture");
    hv::GestureSynth other(99);
    const auto person = other.random_person();
    for (auto gst : {hv::Gesture::L, hv::Gesture::Y}) {
      const auto p = other.pose_of(gst);
      for (int i = 0; i < 15; ++i) gesture_frames.push_back(other.render(p, person));
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }

  static std::vector<std::string> env(int domain) {
    return {"HRC_DOMAIN_ID=" + std::to_string(domain), "HRC_LOG_FORMAT=json", "HRC_DDS=cyclonedds",
            "HRC_MODEL_DIR=" + dir.string()};
  }

  /// The gesture labels the service must publish for gesture_frames (cores run in-process).
  static std::vector<std::string> expected_gestures() {
    const auto net = hv::LandmarkNet::load(dir / "gesture", "hrc-gesture-model");
    hv::GestureFilter f(net.spec().extra["filter_cm"].get<std::vector<std::vector<double>>>(), 10, 0.3);
    std::vector<std::string> out;
    std::size_t last = 4;
    for (const auto& fr : gesture_frames) {
      const auto k = hrc::ml::apply_thresholds(net.logits({hv::normalise_hand(fr)}).front(), net.spec().thresholds);
      (void)f.push(k ? *k : 4);
      if (f.decision() != last && f.decision() != 4) out.push_back(net.spec().classes[f.decision()]);
      last = f.decision();
    }
    return out;
  }
};

/// The test's side: landmark writers, grasp / gesture / health readers.
struct Camera {
  explicit Camera(int domain) {
    auto cfg = hrc::comm::config_from_environment().value();
    cfg.domain_id = domain;
    cfg.vendor = hrc::comm::Vendor::CycloneDds;
    part = hrc::comm::Participant::create(cfg).value();
    hands.emplace(part->create_publisher<msg::HandLandmarks>("perception/hand_landmarks", hrc::comm::qos::sensor_stream()).value());
    poses.emplace(part->create_publisher<msg::PoseLandmarks>("perception/pose_landmarks", hrc::comm::qos::sensor_stream()).value());
    grasps.emplace(part->create_subscriber<msg::GraspedObject>("perception/grasped_object", hrc::comm::qos::state_latched(),
        [this](const msg::GraspedObject& g, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          grasped.push_back(g);
        }).value());
    gestures.emplace(part->create_subscriber<msg::GestureEvent>("perception/gesture", hrc::comm::qos::event(),
        [this](const msg::GestureEvent& e, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          events.push_back(e);
        }).value());
    health.emplace(part->create_subscriber<hrc_system::msg::Health>("system/health", hrc::comm::qos::state_latched(),
        [this](const hrc_system::msg::Health& h, const hrc::comm::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          samples_in = h.samples_in;
        }).value());
  }
  bool connected(std::chrono::seconds timeout) {
    return hrc::comm::wait_until([&] {
      return hands->matched_count() > 0 && poses->matched_count() > 0 &&
             (grasps->matched_count() > 0 || gestures->matched_count() > 0);
    }, timeout);
  }
  std::uint64_t in() {
    std::lock_guard<std::mutex> lock(m);
    return samples_in;
  }
  bool received_grasps(std::size_t n, std::chrono::seconds timeout) {
    return hrc::comm::wait_until([&] {
      std::lock_guard<std::mutex> lock(m);
      return grasped.size() >= n;
    }, timeout);
  }
  /// Index of the played frame a GraspedObject answers (stamp() gives frame i 2000 s + i / 20 s).
  static std::size_t frame_of(const hrc_common::msg::Header& h) {
    return static_cast<std::size_t>(h.stamp.sec - 2000) * 20 + h.stamp.nanosec / 50'000'000u;
  }
  static void stamp(hrc_common::msg::Header& h, std::size_t i) {
    h.stamp.sec = 2000 + static_cast<std::int32_t>(i / 20);
    h.stamp.nanosec = static_cast<std::uint32_t>(i % 20) * 50'000'000u;  // 20 FPS
  }
  void send_pose(const hv::PoseLandmarks& p, std::size_t i) {
    msg::PoseLandmarks out;
    stamp(out.header, i);
    out.score = 1;
    for (std::size_t k = 0; k < 33; ++k) out.landmarks[k] = {p[k][0], p[k][1], p[k][2], 1.0f};
    ASSERT_TRUE(poses->publish(out));
  }
  /// Sends the pose first and waits until the service has it, then pose + hand per frame. Frames from
  /// `gap_at` on are stamped `gap_frames` frames later (the hand was out of sight meanwhile).
  void play(const std::vector<hv::HandLandmarks>& frames, const hv::PoseLandmarks& p,
            std::size_t gap_at = SIZE_MAX, std::size_t gap_frames = 0) {
    // The service's reader can match the pose writer a little after the writer matched it (a loaded
    // machine): resend the first pose until the service has counted one.
    ASSERT_TRUE(hrc::comm::wait_until([&] {
      send_pose(p, 0);
      return hrc::comm::wait_until([&] { return in() >= 1; }, 1s);
    }, 10s));
    all_in = in() + 2 * frames.size();
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::size_t at = i >= gap_at ? i + gap_frames : i;
      send_pose(p, at);
      msg::HandLandmarks h;
      stamp(h.header, at);
      h.handedness = msg::Handedness::HANDEDNESS_RIGHT;
      h.score = 1;
      for (std::size_t k = 0; k < 21; ++k) h.landmarks[k] = {frames[i][k][0], frames[i][k][1], frames[i][k][2], 1.0f};
      ASSERT_TRUE(hands->publish(h));
      std::this_thread::sleep_for(5ms);  // best effort: do not outrun the service's reader
    }
  }

  std::shared_ptr<hrc::comm::Participant> part;
  std::optional<hrc::comm::Publisher<msg::HandLandmarks>> hands;
  std::optional<hrc::comm::Publisher<msg::PoseLandmarks>> poses;
  std::optional<hrc::comm::Subscriber<msg::GraspedObject>> grasps;
  std::optional<hrc::comm::Subscriber<msg::GestureEvent>> gestures;
  std::optional<hrc::comm::Subscriber<hrc_system::msg::Health>> health;
  std::mutex m;
  std::vector<msg::GraspedObject> grasped;
  std::vector<msg::GestureEvent> events;
  std::uint64_t samples_in{0};
  std::uint64_t all_in{0};  ///< samples_in once every sample of the last play() has reached the service
};

/// Every answer the service published equals the core's classification of that frame.
void expect_answers_match_core(Camera& cam, const hv::GraspClassifier& clf) {
  const auto& frames = VisionServiceTest::grasp_frames;
  std::lock_guard<std::mutex> lock(cam.m);
  for (const auto& g : cam.grasped) {
    const std::size_t i = Camera::frame_of(g.header);
    ASSERT_LT(i, frames.size());
    const auto want = clf.classify(hv::normalise_hand(frames[i]));
    EXPECT_EQ(g.object_id, want.name) << "frame " << i;
    EXPECT_NEAR(g.confidence, want.confidence, 1e-4) << "frame " << i;
  }
}

TEST_F(VisionServiceTest, GraspedObjectPerFrameMatchesCore) {
  const int domain = hrc::testing::unique_domain_id(21);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "gesture.enabled=false"}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  cam.play(grasp_frames, pose(false));
  ASSERT_TRUE(cam.received_grasps(grasp_frames.size(), 10s)) << svc.transcript();
  expect_answers_match_core(cam, hv::GraspClassifier::load(dir / "hoi"));
  std::lock_guard<std::mutex> lock(cam.m);
  for (const auto& g : cam.grasped) {
    EXPECT_TRUE(g.grasped);
    EXPECT_EQ(g.hand, msg::Handedness::HANDEDNESS_RIGHT);
    EXPECT_GT(g.confidence, 0.0f);
    EXPECT_LE(g.confidence, 1.0f);
  }
}

TEST_F(VisionServiceTest, PalmModelWithWindowMatchesCoreSmoother) {
  // a box window of 3 frames and an exponential one (hoi.window_alpha)
  const struct {
    std::string set;
    hv::GraspWindow window;
    int domain_seed;
  } cases[] = {{"hoi.window=3", hv::GraspWindow(3), 29}, {"hoi.window_alpha=0.3", hv::GraspWindow::exponential(0.3), 33}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.set);
    const int domain = hrc::testing::unique_domain_id(c.domain_seed);
    Camera cam(domain);
    ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "gesture.enabled=false", "--set",
                      "hoi.model=" + (dir / "hoi_palm").string(), "--set", c.set}, env(domain));
    ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
    cam.play(grasp_frames, pose(false));
    ASSERT_TRUE(cam.received_grasps(grasp_frames.size(), 10s)) << svc.transcript();
    const auto clf = hv::GraspClassifier::load(dir / "hoi_palm");
    ASSERT_EQ(clf.net().spec().transform, "palm");
    hv::GraspSmoother smoother(c.window);  // over the frames the service answered, in order
    std::lock_guard<std::mutex> lock(cam.m);
    for (const auto& g : cam.grasped) {
      const std::size_t i = Camera::frame_of(g.header);
      ASSERT_LT(i, grasp_frames.size());
      const auto want = clf.decide(smoother.push(clf.net().logits({hv::normalise_hand(grasp_frames[i])}).front()));
      EXPECT_EQ(g.object_id, want.name) << "frame " << i;
      EXPECT_NEAR(g.confidence, want.confidence, 1e-4) << "frame " << i;
    }
  }
}

TEST_F(VisionServiceTest, WindowStartsAfreshWhenTheHandWasOutOfSight) {
  const int domain = hrc::testing::unique_domain_id(31);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "gesture.enabled=false", "--set",
                    "hoi.model=" + (dir / "hoi_palm").string(), "--set", "hoi.window=3", "--set",
                    "hoi.reset_after_s=0.5"}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  const std::size_t gap_at = grasp_frames.size() / 2, gap = 20;  // 1 s unseen at 20 FPS
  cam.play(grasp_frames, pose(false), gap_at, gap);
  ASSERT_TRUE(cam.received_grasps(grasp_frames.size(), 10s)) << svc.transcript();
  const auto clf = hv::GraspClassifier::load(dir / "hoi_palm");
  hv::GraspSmoother smoother(3);
  std::size_t last = 0, resets = 0;
  std::lock_guard<std::mutex> lock(cam.m);
  for (const auto& g : cam.grasped) {
    const std::size_t at = Camera::frame_of(g.header);
    const std::size_t i = at >= gap_at + gap ? at - gap : at;
    ASSERT_LT(i, grasp_frames.size());
    if (at - last > 10) {  // more than 0.5 s since the last answered frame: a new window
      smoother.reset();
      ++resets;
    }
    last = at;
    const auto want = clf.decide(smoother.push(clf.net().logits({hv::normalise_hand(grasp_frames[i])}).front()));
    EXPECT_EQ(g.object_id, want.name) << "frame " << i;
    EXPECT_NEAR(g.confidence, want.confidence, 1e-4) << "frame " << i;
  }
  EXPECT_EQ(resets, 1u);
}

TEST_F(VisionServiceTest, EnsembleModelPerFrameMatchesCore) {
  const int domain = hrc::testing::unique_domain_id(30);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "gesture.enabled=false", "--set",
                    "hoi.model=" + (dir / "hoi_ensemble").string()}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  cam.play(grasp_frames, pose(false));
  ASSERT_TRUE(cam.received_grasps(grasp_frames.size(), 10s)) << svc.transcript();
  const auto clf = hv::GraspClassifier::load(dir / "hoi_ensemble");
  ASSERT_EQ(clf.net().members(), 3u);
  expect_answers_match_core(cam, clf);
}

TEST_F(VisionServiceTest, EnsembleWithMissingMemberExitsThreeNamingTheFile) {
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.enabled=false", "--set",
                    "hoi.model=" + (dir / "hoi_ensemble_broken").string()}, env(hrc::testing::unique_domain_id(31)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((dir / "hoi_ensemble_broken" / "member_1.pt").string() + "' is missing"),
            std::string::npos) << svc.transcript();
}

TEST_F(VisionServiceTest, BelowThresholdIsNone) {
  const int domain = hrc::testing::unique_domain_id(22);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.enabled=false", "--set", "hoi.model=" + (dir / "hoi_strict").string(),
                    "--heartbeat-hz", "20"}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  cam.play({grasp_frames.front()}, pose(false));
  ASSERT_TRUE(hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(cam.m);
    return !cam.grasped.empty();
  }, 10s)) << svc.transcript();
  std::lock_guard<std::mutex> lock(cam.m);
  EXPECT_EQ(cam.grasped.front().object_id, "none");
  EXPECT_FALSE(cam.grasped.front().grasped);
  EXPECT_GT(cam.grasped.front().confidence, 0.0f);
}

TEST_F(VisionServiceTest, GestureEventsMatchThresholdsAndFilter) {
  const auto want = expected_gestures();
  ASSERT_FALSE(want.empty()) << "the tiny gesture model never decided on a gesture";
  const int domain = hrc::testing::unique_domain_id(23);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "hoi.enabled=false"}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  cam.play(gesture_frames, pose(false));
  ASSERT_TRUE(hrc::comm::wait_until([&] {
    std::lock_guard<std::mutex> lock(cam.m);
    return cam.events.size() >= want.size();
  }, 10s)) << svc.transcript();
  ASSERT_TRUE(hrc::comm::wait_until([&] { return cam.in() >= cam.all_in; }, 10s));
  std::lock_guard<std::mutex> lock(cam.m);
  std::vector<std::string> got;
  for (const auto& e : cam.events) {
    got.push_back(e.label);
    EXPECT_EQ(e.kind, msg::GestureKind::GESTURE_CUSTOM);
    EXPECT_EQ(e.handedness, msg::Handedness::HANDEDNESS_RIGHT);
    EXPECT_GT(e.confidence, 0.0f);
    EXPECT_LE(e.confidence, 1.0f);
  }
  EXPECT_EQ(got, want);
}

TEST_F(VisionServiceTest, FaceInHandBoxGatesGestures) {
  const int domain = hrc::testing::unique_domain_id(24);
  Camera cam(domain);
  ChildProcess svc({HRC_VISION_BIN, "--heartbeat-hz", "20", "--set", "hoi.enabled=false"}, env(domain));
  ASSERT_TRUE(cam.connected(20s)) << svc.transcript();
  cam.play(gesture_frames, pose(true));
  // Every frame reached the service (its health says so) and none passed the gate.
  ASSERT_TRUE(hrc::comm::wait_until([&] { return cam.in() >= cam.all_in; }, 10s)) << svc.transcript();
  std::lock_guard<std::mutex> lock(cam.m);
  EXPECT_TRUE(cam.events.empty());
}

TEST_F(VisionServiceTest, MissingModelExitsThreeNamingTheDirectory) {
  const auto missing = dir / "no_such_gesture_model";
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.model=" + missing.string()}, env(hrc::testing::unique_domain_id(25)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find(missing.string()), std::string::npos) << svc.transcript();
}

TEST_F(VisionServiceTest, DefaultHoiModelDirComesFromEnvironment) {
  auto e = env(hrc::testing::unique_domain_id(26));
  e.back() = "HRC_MODEL_DIR=" + (dir / "elsewhere").string();
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.enabled=false"}, e);
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((dir / "elsewhere" / "hoi").string()), std::string::npos) << svc.transcript();
}

TEST_F(VisionServiceTest, GestureModelWithoutFilterMatrixExitsThree) {
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.model=" + (dir / "gesture_no_cm").string()},
                   env(hrc::testing::unique_domain_id(27)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find((dir / "gesture_no_cm" / "meta.json").string() + "': field 'extra.filter_cm'"),
            std::string::npos) << svc.transcript();
}

TEST_F(VisionServiceTest, WrongModelKindExitsThree) {
  // A grasp model where the gesture model is expected: the format tag does not match.
  ChildProcess svc({HRC_VISION_BIN, "--set", "gesture.model=" + (dir / "hoi").string()},
                   env(hrc::testing::unique_domain_id(28)));
  EXPECT_EQ(exit_status(svc, 20s), hrc::service::exit_code::kDependencyUnavailable) << svc.transcript();
  EXPECT_NE(svc.transcript().find("hrc-gesture-model"), std::string::npos) << svc.transcript();
}

}  // namespace
