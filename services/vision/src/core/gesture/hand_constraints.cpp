#include "gesture/hand_constraints.hpp"

#include <cmath>

namespace hrc::vision {

namespace {
std::array<float, 2> hand_centre(const PoseLandmarks& pose, bool right) {
  const int ids[2][4] = {{15, 17, 19, 21}, {16, 18, 20, 22}};
  std::array<float, 2> c{0, 0};
  for (int i : ids[right ? 1 : 0]) {
    c[0] += pose[static_cast<std::size_t>(i)][0] / 4.0f;
    c[1] += pose[static_cast<std::size_t>(i)][1] / 4.0f;
  }
  return c;
}
}  // namespace

Box hand_box(const PoseLandmarks& pose, bool right, const ConstraintConfig& cfg) {
  const auto c = hand_centre(pose, right);
  const float shoulders = std::hypot(pose[11][0] - pose[12][0], pose[11][1] - pose[12][1]);
  const float h = 0.5f * cfg.box_ratio * shoulders;
  return {c[0] - h, c[1] - h, c[0] + h, c[1] + h};
}

ConstraintResult check_constraints(const PoseLandmarks& pose, bool right, const ConstraintConfig& cfg) {
  ConstraintResult r;
  const auto c = hand_centre(pose, right);
  const float shoulder_y = 0.5f * (pose[11][1] + pose[12][1]);
  const float hip_y = 0.5f * (pose[23][1] + pose[24][1]);
  r.hand_level = c[1] < shoulder_y + cfg.chest_ratio * (hip_y - shoulder_y);
  const Box box = hand_box(pose, right, cfg);
  r.hands_apart = !box.overlaps(hand_box(pose, !right, cfg));
  r.face_clear = true;
  for (std::size_t i = 0; i <= 10; ++i) {
    if (box.contains(pose[i][0], pose[i][1])) r.face_clear = false;
  }
  return r;
}

}  // namespace hrc::vision
