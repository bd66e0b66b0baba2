#include <gtest/gtest.h>

#include "gesture/hand_constraints.hpp"

namespace hv = hrc::vision;

namespace {

// Upright person facing the camera: shoulders at y 0.4, hips at y 0.8, face around (0.5, 0.25).
struct ConstraintTest : testing::Test {
  hv::PoseLandmarks pose{};
  void SetUp() override {
    for (std::size_t i = 0; i <= 10; ++i) pose[i] = {0.5f + 0.01f * float(i % 3), 0.25f, 0.f};
    pose[11] = {0.6f, 0.4f, 0.f};
    pose[12] = {0.4f, 0.4f, 0.f};
    pose[23] = {0.58f, 0.8f, 0.f};
    pose[24] = {0.42f, 0.8f, 0.f};
    place(false, 0.65f, 0.9f);  // left hand down
    place(true, 0.2f, 0.45f);   // right hand raised to the side, above chest (0.6)
  }
  void place(bool right, float x, float y) {
    for (int i : right ? std::array<int, 4>{16, 18, 20, 22} : std::array<int, 4>{15, 17, 19, 21}) {
      pose[static_cast<std::size_t>(i)] = {x, y, 0.f};
    }
  }
};

}  // namespace

TEST_F(ConstraintTest, RaisedHandPasses) {
  const auto r = hv::check_constraints(pose, true);
  EXPECT_TRUE(r.hand_level);
  EXPECT_TRUE(r.hands_apart);
  EXPECT_TRUE(r.face_clear);
  EXPECT_TRUE(r.ok());
}

TEST_F(ConstraintTest, HandBelowChestFails) {
  place(true, 0.2f, 0.65f);
  EXPECT_FALSE(hv::check_constraints(pose, true).hand_level);
  EXPECT_FALSE(hv::check_constraints(pose, true).ok());
}

TEST_F(ConstraintTest, OverlappingHandsFail) {
  place(false, 0.23f, 0.47f);
  EXPECT_FALSE(hv::check_constraints(pose, true).hands_apart);
}

TEST_F(ConstraintTest, HandOverFaceFails) {
  place(true, 0.5f, 0.27f);
  const auto r = hv::check_constraints(pose, true);
  EXPECT_TRUE(r.hand_level);
  EXPECT_FALSE(r.face_clear);
}

TEST_F(ConstraintTest, BoxSizeFollowsShoulders) {
  const auto b = hv::hand_box(pose, true);
  EXPECT_NEAR(b.x1 - b.x0, 0.5f * 0.2f, 1e-6);  // box_ratio 0.5 x shoulder width 0.2
}
