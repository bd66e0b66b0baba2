#include "hand_frame.hpp"

#include <cmath>

namespace hrc::vision {

namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 scaled(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
V3 point(const HandLandmarks& h, std::size_t i) { return {h[i][0], h[i][1], h[i][2]}; }

constexpr double kEps = 1e-9;

}  // namespace

bool known_hand_transform(const std::string& t) { return t == "none" || t == "palm" || t == "palm2d"; }

HandLandmarks transform_hand(const HandLandmarks& hand, const std::string& t) {
  if (t == "none") return hand;
  if (t == "palm") return palm_frame(hand);
  if (t == "palm2d") return palm_frame_2d(hand);
  throw ModelError("unknown hand transform '" + t + "' (expected none, palm or palm2d)");
}

HandLandmarks palm_frame(const HandLandmarks& hand) {
  const V3 wrist = point(hand, 0), index = point(hand, 5), pinky = point(hand, 17);
  const V3 mid{0.5 * (index[0] + pinky[0]) - wrist[0], 0.5 * (index[1] + pinky[1]) - wrist[1],
               0.5 * (index[2] + pinky[2]) - wrist[2]};  // wrist -> mid(5, 17)
  const double len = std::sqrt(dot(mid, mid));
  HandLandmarks out{};
  V3 e1{1, 0, 0}, e2{0, 1, 0}, e3{0, 0, 1};
  double scale = 1.0;
  const V3 across = sub(index, pinky);
  const V3 e2raw = sub(across, scaled(mid, len > kEps ? dot(across, mid) / (len * len) : 0.0));
  const double l2 = std::sqrt(dot(e2raw, e2raw));
  if (len > kEps && l2 > kEps) {
    e1 = scaled(mid, 1.0 / len);
    e2 = scaled(e2raw, 1.0 / l2);
    e3 = cross(e1, e2);
    scale = 1.0 / len;
  }
  for (std::size_t i = 0; i < 21; ++i) {
    const V3 d = sub(point(hand, i), wrist);
    out[i] = {static_cast<float>(dot(d, e1) * scale), static_cast<float>(dot(d, e2) * scale),
              static_cast<float>(dot(d, e3) * scale)};
  }
  return out;
}

HandLandmarks palm_frame_2d(const HandLandmarks& hand) {
  const double mx = 0.5 * (hand[5][0] + hand[17][0]) - hand[0][0];
  const double my = 0.5 * (hand[5][1] + hand[17][1]) - hand[0][1];
  const double len = std::hypot(mx, my);
  // rotate (mx, my) onto +y: x' = (x*my - y*mx)/len, y' = (x*mx + y*my)/len
  const double c = len > kEps ? my / len : 1.0, s = len > kEps ? mx / len : 0.0;
  const double scale = len > kEps ? 1.0 / len : 1.0;
  HandLandmarks out{};
  for (std::size_t i = 0; i < 21; ++i) {
    const double x = hand[i][0] - hand[0][0], y = hand[i][1] - hand[0][1], z = hand[i][2] - hand[0][2];
    out[i] = {static_cast<float>((x * c - y * s) * scale), static_cast<float>((x * s + y * c) * scale),
              static_cast<float>(z * scale)};
  }
  return out;
}

HandLandmarks mirror_x(const HandLandmarks& hand) {
  HandLandmarks out = hand;
  for (auto& p : out) p[0] = 1.0f - p[0];
  return out;
}

}  // namespace hrc::vision
