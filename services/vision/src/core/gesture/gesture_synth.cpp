#include "gesture/gesture_synth.hpp"

#include <algorithm>
#include <cmath>

#include "hoi/hand_preprocess.hpp"

namespace hrc::vision {

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);
using Vec = std::array<float, 3>;

Vec rotate(const Vec& v, float roll, float pitch, float yaw) {
  // z (in-plane) then x then y rotations.
  Vec a{v[0] * std::cos(roll) - v[1] * std::sin(roll), v[0] * std::sin(roll) + v[1] * std::cos(roll), v[2]};
  Vec b{a[0], a[1] * std::cos(pitch) - a[2] * std::sin(pitch), a[1] * std::sin(pitch) + a[2] * std::cos(pitch)};
  return {b[0] * std::cos(yaw) + b[2] * std::sin(yaw), b[1], -b[0] * std::sin(yaw) + b[2] * std::cos(yaw)};
}

// Segment lengths (palm units) and MCP base positions of the fingers; y points to the fingertips,
// x across the palm (thumb side negative), z out of the palm.
constexpr float kSeg[5][3] = {{0.35f, 0.30f, 0.25f}, {0.40f, 0.25f, 0.20f}, {0.45f, 0.28f, 0.22f},
                              {0.42f, 0.26f, 0.20f}, {0.32f, 0.20f, 0.18f}};
constexpr float kBaseX[5] = {-0.25f, -0.30f, -0.10f, 0.10f, 0.28f};
constexpr float kBaseY[5] = {0.25f, 0.90f, 0.95f, 0.90f, 0.80f};

HandPose prototype(Gesture g) {
  const float c = 90 * kDeg;  // curled
  HandPose p{};
  auto curl = [&](std::size_t f) { p[f] = {0, c, 1.6f * c * 0.7f, 0.7f * c}; };
  switch (g) {
    case Gesture::A:
      for (std::size_t f = 1; f < 5; ++f) curl(f);
      p[0] = {-10 * kDeg, 0, 10 * kDeg, 0};
      break;
    case Gesture::F:
      p[1] = {0, 50 * kDeg, 70 * kDeg, 40 * kDeg};
      p[2] = {5 * kDeg, 0, 0, 0}; p[3] = {10 * kDeg, 0, 0, 0}; p[4] = {18 * kDeg, 0, 0, 0};
      p[0] = {-35 * kDeg, 55 * kDeg, 30 * kDeg, 20 * kDeg};
      break;
    case Gesture::L:
      for (std::size_t f = 2; f < 5; ++f) curl(f);
      p[1] = {0, 0, 0, 0};
      p[0] = {-80 * kDeg, 0, 0, 0};
      break;
    case Gesture::Y:
      for (std::size_t f = 1; f < 4; ++f) curl(f);
      p[4] = {30 * kDeg, 0, 0, 0};
      p[0] = {-70 * kDeg, 0, 0, 0};
      break;
    case Gesture::None:
      break;
  }
  return p;
}

float pose_distance(const HandPose& a, const HandPose& b) {
  float d = 0;
  for (std::size_t f = 0; f < 5; ++f) for (std::size_t j = 0; j < 4; ++j) d += std::abs(a[f][j] - b[f][j]);
  return d;
}

}  // namespace

Person GestureSynth::random_person() {
  Person p;
  for (auto& s : p.length_scale) s = uni(0.88f, 1.12f);
  p.palm_width = uni(0.88f, 1.12f);
  for (auto& f : p.offset) for (auto& a : f) a = gauss(8 * kDeg);
  p.roll = gauss(10 * kDeg);
  p.pitch = gauss(10 * kDeg);
  p.yaw = gauss(10 * kDeg);
  return p;
}

HandPose GestureSynth::pose_of(Gesture g) {
  if (g != Gesture::None) return prototype(g);
  const int kind = static_cast<int>(uni(0.f, 10.f));
  HandPose p{};
  if (kind == 0) return p;  // open palm
  if (kind == 1) {          // pointing (index only, thumb tucked)
    p = prototype(Gesture::A);
    p[1] = {0, 0, 0, 0};
    p[0] = {10 * kDeg, 40 * kDeg, 30 * kDeg, 20 * kDeg};
    return p;
  }
  for (;;) {  // random pose, not within a margin of a prototype
    for (std::size_t f = 0; f < 5; ++f) {
      p[f] = {uni(-20 * kDeg, 20 * kDeg) + (f == 0 ? uni(-60 * kDeg, 0) : 0), uni(0, 90 * kDeg), uni(0, 100 * kDeg),
              uni(0, 70 * kDeg)};
    }
    bool near = false;
    for (int g2 = 0; g2 < 4; ++g2) near = near || pose_distance(p, prototype(static_cast<Gesture>(g2))) < 1.2f;
    if (!near) return p;
  }
}

HandLandmarks GestureSynth::render(const HandPose& pose, const Person& person) {
  HandLandmarks h{};
  const float roll = person.roll + uni(-25 * kDeg, 25 * kDeg);
  const float pitch = person.pitch + uni(-30 * kDeg, 30 * kDeg);
  const float yaw = person.yaw + uni(-30 * kDeg, 30 * kDeg);
  for (std::size_t f = 0; f < 5; ++f) {
    Vec pos{kBaseX[f] * person.palm_width, kBaseY[f], 0};
    if (f == 0) pos = {kBaseX[0] * person.palm_width, kBaseY[0], 0};
    const float abd = pose[f][0] + person.offset[f][0] + gauss(4 * kDeg);
    float elev = 0;  // cumulative flexion angle towards the palm (-z)
    const std::size_t first = f == 0 ? 1 : 1 + 4 * f;
    h[first] = pos;
    for (std::size_t s = 0; s < 3; ++s) {
      elev += std::max(0.f, pose[f][s + 1] + person.offset[f][s + 1] + gauss(4 * kDeg));
      const float len = kSeg[f][s] * person.length_scale[f];
      // Thumb flexes across the palm (+x, -z); fingers flex towards -z.
      Vec d = f == 0 ? Vec{-std::cos(elev) * std::sin(-abd + 40 * kDeg) + std::sin(elev) * 0.6f,
                           std::cos(elev) * std::cos(-abd + 40 * kDeg), -std::sin(elev) * 0.8f}
                     : Vec{std::sin(abd) * std::cos(elev), std::cos(abd) * std::cos(elev), -std::sin(elev)};
      pos = {pos[0] + len * d[0], pos[1] + len * d[1], pos[2] + len * d[2]};
      h[first + s + 1] = pos;
    }
  }
  // MediaPipe thumb: 1 CMC, 2 MCP, 3 IP, 4 TIP -> the loop wrote 1..4; fingers 5..20; wrist 0 at origin.
  h[0] = {0, 0, 0};
  for (auto& p : h) {
    p = rotate(p, roll, pitch, yaw);
    for (auto& v : p) v += gauss(0.015f * 2.0f);
  }
  return normalise_hand(h);
}

GestureSequence GestureSynth::frames(const std::vector<Gesture>& classes, std::size_t n_per_class, std::size_t people) {
  GestureSequence s;
  std::vector<Person> ps;
  for (std::size_t i = 0; i < people; ++i) ps.push_back(random_person());
  for (auto g : classes) {
    for (std::size_t i = 0; i < n_per_class; ++i) {
      s.frames.push_back(render(pose_of(g), ps[i % ps.size()]));
      s.label.push_back(static_cast<std::size_t>(g));
      s.transition.push_back(false);
    }
  }
  return s;
}

GestureSequence GestureSynth::sequence(const Person& p, std::size_t segments, std::size_t hold_min,
                                       std::size_t hold_max, std::size_t transition, double none_prob) {
  GestureSequence s;
  HandPose prev = pose_of(Gesture::None);
  for (std::size_t k = 0; k < segments; ++k) {
    const auto g = uni(0.f, 1.f) < none_prob ? Gesture::None : static_cast<Gesture>(static_cast<int>(uni(0.f, 4.f)) % 4);
    const HandPose target = pose_of(g);
    for (std::size_t t = 1; t <= transition; ++t) {
      const float a = static_cast<float>(t) / static_cast<float>(transition + 1);
      HandPose mix{};
      for (std::size_t f = 0; f < 5; ++f) for (std::size_t j = 0; j < 4; ++j) mix[f][j] = (1 - a) * prev[f][j] + a * target[f][j];
      s.frames.push_back(render(mix, p));
      s.label.push_back(static_cast<std::size_t>(Gesture::None));
      s.transition.push_back(true);
    }
    const auto hold = hold_min + static_cast<std::size_t>(uni(0.f, static_cast<float>(hold_max - hold_min + 1)));
    for (std::size_t t = 0; t < hold; ++t) {
      // NONE holds drift through random poses slowly: re-draw every 5 frames.
      const HandPose cur = (g == Gesture::None && t % 5 == 4) ? pose_of(g) : target;
      s.frames.push_back(render(cur, p));
      s.label.push_back(static_cast<std::size_t>(g));
      s.transition.push_back(false);
    }
    prev = target;
  }
  return s;
}

}  // namespace hrc::vision
