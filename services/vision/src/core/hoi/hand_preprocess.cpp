#include "hoi/hand_preprocess.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace hrc::vision {

namespace {

template <std::size_t N>
std::array<double, 2> centroid2(const std::array<std::array<float, 3>, N>& pts, const std::vector<std::size_t>& idx) {
  std::array<double, 2> c{0, 0};
  for (auto i : idx) { c[0] += pts[i][0]; c[1] += pts[i][1]; }
  c[0] /= static_cast<double>(idx.size());
  c[1] /= static_cast<double>(idx.size());
  return c;
}

double dist(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

nlohmann::json parse_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("invalid JSON in '" + file.string() + "': " + e.what());
  }
}

template <std::size_t N>
std::array<std::array<float, 3>, N> points(const nlohmann::json& j, const std::filesystem::path& file) {
  if (!j.is_array() || j.size() != N) {
    throw std::runtime_error("'" + file.string() + "': expected " + std::to_string(N) + " landmarks, found " +
                             std::to_string(j.is_array() ? j.size() : 0));
  }
  std::array<std::array<float, 3>, N> p{};
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t c = 0; c < 3; ++c) p[i][c] = j[i][c].get<float>();
  }
  return p;
}

}  // namespace

std::optional<std::size_t> select_right_hand(const RawFrame& frame) {
  if (frame.hands.empty() || !frame.pose) return std::nullopt;
  std::vector<std::size_t> all(21);
  for (std::size_t i = 0; i < 21; ++i) all[i] = i;
  const auto right = centroid2(*frame.pose, {16, 18, 20, 22});
  const auto left = centroid2(*frame.pose, {15, 17, 19, 21});
  std::optional<std::size_t> best;
  double best_d = 0;
  for (std::size_t h = 0; h < frame.hands.size(); ++h) {
    const auto c = centroid2(frame.hands[h].image, all);
    const double dr = dist(c, right);
    if (dr < dist(c, left) && (!best || dr < best_d)) { best = h; best_d = dr; }
  }
  return best;
}

HandLandmarks normalise_hand(const HandLandmarks& hand) {
  std::array<double, 3> c{0, 0, 0};
  for (const auto& p : hand) for (std::size_t k = 0; k < 3; ++k) c[k] += p[k];
  for (auto& v : c) v /= 21.0;
  double m = 0;
  for (const auto& p : hand) for (std::size_t k = 0; k < 3; ++k) m = std::max(m, std::abs(p[k] - c[k]));
  if (m == 0) m = 1;
  HandLandmarks out{};
  for (std::size_t i = 0; i < 21; ++i) {
    for (std::size_t k = 0; k < 3; ++k) out[i][k] = static_cast<float>(((hand[i][k] - c[k]) / m + 1.0) / 2.0);
  }
  return out;
}

std::vector<HandLandmarks> preprocess_session(const std::vector<RawFrame>& frames) {
  std::vector<HandLandmarks> out;
  for (const auto& f : frames) {
    if (auto h = select_right_hand(f)) out.push_back(normalise_hand(f.hands[*h].image));
  }
  return out;
}

std::vector<RawFrame> load_raw_session(const std::filesystem::path& file) {
  const auto j = parse_file(file);
  std::vector<RawFrame> frames;
  for (const auto& f : j) {
    RawFrame rf;
    for (const auto& h : f.value("hands", nlohmann::json::array())) {
      rf.hands.push_back({h.value("handedness", ""), points<21>(h.at("hand_landmarks"), file)});
    }
    if (f.contains("pose") && f["pose"].is_object() && f["pose"].contains("pose_landmarks") &&
        !f["pose"]["pose_landmarks"].empty()) {
      rf.pose = points<33>(f["pose"]["pose_landmarks"], file);
    }
    frames.push_back(std::move(rf));
  }
  return frames;
}

std::vector<HandLandmarks> load_preprocessed(const std::filesystem::path& file) {
  const auto j = parse_file(file);
  std::vector<HandLandmarks> out;
  for (const auto& f : j) out.push_back(points<21>(f.at("points"), file));
  return out;
}

}  // namespace hrc::vision
