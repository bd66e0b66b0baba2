#include "hand_augment.hpp"

#include <cmath>
#include <sstream>

namespace hrc::vision {

namespace {

using V3 = std::array<double, 3>;
constexpr double kEps = 1e-9;
constexpr std::size_t kFingerBase[5] = {1, 5, 9, 13, 17};

V3 at(const HandLandmarks& h, std::size_t i) { return {h[i][0], h[i][1], h[i][2]}; }
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const V3& a) { return std::sqrt(dot(a, a)); }
double cosine(const V3& a, const V3& b) {
  const double n = norm(a) * norm(b);
  return n > kEps ? dot(a, b) / n : 1.0;
}
V3 centroid(const HandLandmarks& h) {
  V3 c{0, 0, 0};
  for (const auto& p : h)
    for (int k = 0; k < 3; ++k) c[k] += p[k] / 21.0;
  return c;
}

std::vector<std::string> parts(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, '+')) out.push_back(item);
  return out;
}

}  // namespace

HandLandmarks rotate_hand(const HandLandmarks& hand, double ax, double ay, double az, double deg) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  if (n < kEps) return hand;
  ax /= n, ay /= n, az /= n;
  const double t = deg * M_PI / 180.0, c = std::cos(t), s = std::sin(t), C = 1 - c;
  const double r[3][3] = {{c + ax * ax * C, ax * ay * C - az * s, ax * az * C + ay * s},
                          {ay * ax * C + az * s, c + ay * ay * C, ay * az * C - ax * s},
                          {az * ax * C - ay * s, az * ay * C + ax * s, c + az * az * C}};
  const V3 m = centroid(hand);
  HandLandmarks out{};
  for (std::size_t i = 0; i < 21; ++i) {
    const V3 d = sub(at(hand, i), m);
    for (int k = 0; k < 3; ++k) out[i][k] = static_cast<float>(m[k] + r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2]);
  }
  return out;
}

HandLandmarks augment_hand(const HandLandmarks& hand, const HandAugment& a, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HandLandmarks h = hand;
  if (a.finger > 0) {
    const HandLandmarks src = h;
    for (std::size_t f = 0; f < 5; ++f) {
      const double k = 1.0 + a.finger * u(rng);
      // base bone from the wrist, then the three bones of the finger; each point follows its bones
      V3 prev_src = at(src, 0), prev_dst = at(src, 0);
      for (std::size_t j = 0; j < 4; ++j) {
        const std::size_t i = kFingerBase[f] + j;
        const V3 bone = sub(at(src, i), prev_src);
        const V3 dst{prev_dst[0] + k * bone[0], prev_dst[1] + k * bone[1], prev_dst[2] + k * bone[2]};
        for (int c = 0; c < 3; ++c) h[i][c] = static_cast<float>(dst[c]);
        prev_src = at(src, i);
        prev_dst = dst;
      }
    }
  }
  if (a.bend > 0) {
    std::normal_distribution<double> g(0.0, 1.0);
    for (std::size_t f = 0; f < 5; ++f) {
      for (std::size_t j = 0; j < 3; ++j) {  // joint at base + j moves the points after it
        const std::size_t joint = kFingerBase[f] + j;
        double ax = g(rng), ay = g(rng), az = g(rng);
        const double n = std::sqrt(ax * ax + ay * ay + az * az);
        if (n < kEps) continue;
        ax /= n, ay /= n, az /= n;
        const double t = a.bend * u(rng) * M_PI / 180.0, c = std::cos(t), s = std::sin(t), C = 1 - c;
        const double r[3][3] = {{c + ax * ax * C, ax * ay * C - az * s, ax * az * C + ay * s},
                                {ay * ax * C + az * s, c + ay * ay * C, ay * az * C - ax * s},
                                {az * ax * C - ay * s, az * ay * C + ax * s, c + az * az * C}};
        const V3 o = at(h, joint);
        for (std::size_t i = joint + 1; i < kFingerBase[f] + 4; ++i) {
          const V3 d = sub(at(h, i), o);
          for (int k = 0; k < 3; ++k) h[i][k] = static_cast<float>(o[k] + r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2]);
        }
      }
    }
  }
  if (a.rotate > 0) {
    std::normal_distribution<double> g(0.0, 1.0);
    const double ax = g(rng), ay = g(rng), az = g(rng);
    h = rotate_hand(h, ax, ay, az, a.rotate * u(rng));
  }
  if (a.depth > 0) {
    const double k = 1.0 + a.depth * u(rng);
    const double mz = centroid(h)[2];
    for (auto& p : h) p[2] = static_cast<float>(mz + k * (p[2] - mz));
  }
  if (a.scale > 0) {
    const double k = 1.0 + a.scale * u(rng);
    const V3 m = centroid(h);
    for (auto& p : h)
      for (int c = 0; c < 3; ++c) p[c] = static_cast<float>(m[c] + k * (p[c] - m[c]));
  }
  if (a.noise > 0) {
    std::normal_distribution<float> g(0.0f, static_cast<float>(a.noise));
    for (auto& p : h)
      for (auto& v : p) v += g(rng);
  }
  return h;
}

bool known_features(const std::string& features) {
  const auto p = parts(features);
  if (p.empty() || p[0] != "xyz") return false;
  bool dist = false, angles = false;
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (p[i] == "dist" && !dist) dist = true;
    else if (p[i] == "angles" && !angles) angles = true;
    else return false;
  }
  return true;
}

std::size_t extra_feature_count(const std::string& features) {
  std::size_t n = 0;
  for (const auto& p : parts(features)) n += p == "dist" ? 210 : p == "angles" ? 19 : 0;
  return n;
}

std::vector<float> extra_features(const HandLandmarks& h, const std::string& features) {
  std::vector<float> out;
  for (const auto& p : parts(features)) {
    if (p == "dist") {
      const V3 mid{0.5 * (h[5][0] + h[17][0]), 0.5 * (h[5][1] + h[17][1]), 0.5 * (h[5][2] + h[17][2])};
      const double len = norm(sub(mid, at(h, 0)));
      const double s = len > kEps ? 1.0 / len : 1.0;
      for (std::size_t i = 0; i < 21; ++i)
        for (std::size_t j = i + 1; j < 21; ++j) out.push_back(static_cast<float>(norm(sub(at(h, i), at(h, j))) * s));
    } else if (p == "angles") {
      for (std::size_t f = 0; f < 5; ++f) {
        std::size_t prev = 0;
        V3 last{};
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t i = kFingerBase[f] + j;
          const V3 bone = sub(at(h, i), at(h, prev));
          if (j > 0) out.push_back(static_cast<float>(cosine(last, bone)));
          last = bone;
          prev = i;
        }
      }
      const std::size_t first[5] = {2, 5, 9, 13, 17};  // proximal bone first -> first + 1
      for (std::size_t f = 0; f + 1 < 5; ++f) {
        const V3 a = sub(at(h, first[f] + 1), at(h, first[f]));
        const V3 b = sub(at(h, first[f + 1] + 1), at(h, first[f + 1]));
        out.push_back(static_cast<float>(cosine(a, b)));
      }
    }
  }
  return out;
}

}  // namespace hrc::vision
