#include "core/take_generator.hpp"

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

namespace hrc::collaboration {

namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

struct Body {
  Vec3 head, left, right;
  Vec9 vec() const {
    Vec9 v;
    v << head, left, right;
    return v;
  }
};

Body lerp(const Body& a, const Body& b, double w) {
  return {a.head + w * (b.head - a.head), a.left + w * (b.left - a.left), a.right + w * (b.right - a.right)};
}

double smooth(double x) { x = std::clamp(x, 0.0, 1.0); return x * x * (3.0 - 2.0 * x); }

struct User {
  double h{1.75};
  double tempo{1.0};
  std::array<double, 8> amp{};  // G1..G6, S1, S2
  double wave_cycles{2.5};
};

/// Canonical postures at base position (bx, by), facing +x.
Body stand(double bx, double by, double h) {
  return {{bx, by, 0.93 * h}, {bx + 0.05, by + 0.22, 0.47 * h}, {bx + 0.05, by - 0.22, 0.47 * h}};
}
Body sit(double bx, double by, double h) {
  return {{bx - 0.05, by, 0.68 * h}, {bx + 0.3, by + 0.2, 0.33 * h}, {bx + 0.3, by - 0.2, 0.33 * h}};
}
Body bent(double bx, double by, double h, double a) {
  return {{bx + 0.3 * a, by, (0.93 - 0.15 * a) * h}, {bx + 0.5 * a, by + 0.22, 0.5 * h}, {bx + 0.5 * a, by - 0.22, 0.5 * h}};
}
Vec3 carry_hand(double bx, double by, double h) { return {bx + 0.3, by - 0.15, 0.6 * h}; }

enum class Kind { Rest, Trigger, Sync };

struct Segment {
  std::string name;
  Kind kind;
  double nominal_s;
  int amp_index;  // into User::amp, -1 for rests
  double dx;      // base displacement along x over the segment (walks)
  std::function<Body(double phi, double bx, double by, const User& u, double a)> pose;
};

std::vector<Segment> protocol() {
  std::vector<Segment> s;
  auto rest_stand = [](double, double bx, double by, const User& u, double) { return stand(bx, by, u.h); };
  s.push_back({"rest0", Kind::Rest, 1.2, -1, 0, [](double, double bx, double by, const User& u, double) { return sit(bx, by, u.h); }});
  s.push_back({"G1", Kind::Trigger, 1.4, 0, 0, [](double phi, double bx, double by, const User& u, double a) {
    Body b = lerp(sit(bx, by, u.h), stand(bx, by, u.h), smooth(phi));
    b.head.x() += 0.2 * a * std::sin(kPi * phi);
    return b; }});
  s.push_back({"rest1", Kind::Rest, 1.2, -1, 0, rest_stand});
  s.push_back({"G2", Kind::Trigger, 2.0, 1, 0, [](double phi, double bx, double by, const User& u, double a) {
    Body b = stand(bx, by, u.h);
    const Vec3 raised{bx + 0.15, by - 0.35 * a, 1.0 * u.h};
    if (phi < 0.25) b.right = b.right + smooth(phi / 0.25) * (raised - b.right);
    else if (phi < 0.8) { b.right = raised; b.right.y() += 0.12 * a * std::sin(2 * kPi * u.wave_cycles * (phi - 0.25) / 0.55); }
    else b.right = raised + smooth((phi - 0.8) / 0.2) * (b.right - raised);
    return b; }});
  s.push_back({"rest2", Kind::Rest, 1.2, -1, 0, rest_stand});
  s.push_back({"G3", Kind::Trigger, 1.6, 2, 0, [](double phi, double bx, double by, const User& u, double a) {
    Body b = stand(bx, by, u.h);
    const Vec3 low{bx + 0.35, by - 0.25, (0.47 - 0.25 * a) * u.h};
    b.head += Vec3{0.12 * a, 0, -0.12 * a * u.h} * std::sin(kPi * phi);
    b.right = phi < 0.5 ? b.right + smooth(phi / 0.5) * (low - b.right)
                        : low + smooth((phi - 0.5) / 0.5) * (carry_hand(bx, by, u.h) - low);
    return b; }});
  s.push_back({"S1", Kind::Sync, 5.0, 6, 2.5, [](double phi, double bx, double by, const User& u, double a) {
    const double x = bx + 2.5 * (phi - std::sin(2 * kPi * phi) / (2 * kPi));
    const double steps = 8.0;
    Body b = stand(x, by, u.h);
    b.right = carry_hand(x, by, u.h);
    b.head.z() += 0.025 * a * std::sin(2 * kPi * steps * phi);
    b.left.x() += 0.12 * a * std::sin(kPi * steps * phi);
    b.head.y() += 0.03 * a * std::sin(kPi * steps * phi);
    return b; }});
  s.push_back({"G4", Kind::Trigger, 1.5, 3, 0, [](double phi, double bx, double by, const User& u, double a) {
    Body b = stand(bx, by, u.h);
    const Vec3 table{bx + 0.45, by - 0.2, (0.6 - 0.18 * a) * u.h};
    b.head += Vec3{0.06 * a, 0, -0.05 * a * u.h} * std::sin(kPi * phi);
    const Vec3 side = b.right;
    b.right = phi < 0.5 ? carry_hand(bx, by, u.h) + smooth(phi / 0.5) * (table - carry_hand(bx, by, u.h))
                        : table + smooth((phi - 0.5) / 0.5) * (side - table);
    return b; }});
  s.push_back({"rest3", Kind::Rest, 1.2, -1, 0, rest_stand});
  s.push_back({"G5", Kind::Trigger, 1.6, 4, 0, [](double phi, double bx, double by, const User& u, double a) {
    return lerp(stand(bx, by, u.h), bent(bx, by, u.h, a), smooth(phi)); }});
  s.push_back({"S2", Kind::Sync, 4.5, 7, 1.5, [](double phi, double bx, double by, const User& u, double a) {
    const double x = bx + 1.5 * (phi - std::sin(2 * kPi * phi) / (2 * kPi));
    Body b = bent(x, by, u.h, a);
    b.head.z() += 0.015 * std::sin(2 * kPi * 7.0 * phi);
    b.head.y() += 0.02 * std::sin(kPi * 7.0 * phi);
    return b; }});
  s.push_back({"G6", Kind::Trigger, 1.3, 5, 0, [](double phi, double bx, double by, const User& u, double a) {
    return lerp(bent(bx, by, u.h, a), stand(bx, by, u.h), smooth(phi)); }});
  s.push_back({"rest4", Kind::Rest, 1.2, -1, 0, rest_stand});
  return s;
}

/// Time -> phase of one segment instance: warped tempo plus an optional hold (pause).
struct Timing {
  double start{0}, dur{0};       // moving time excluding the pause
  double warp{0};
  double pause_at{-1}, pause_s{0};  // phase of the pause and its length
  double total() const { return dur + pause_s; }
  double phase(double t) const {  // t relative to start
    double u = t / dur;
    if (pause_at >= 0) {
      const double tp = pause_at * dur;  // pause starts at this moving time (u = pause_at before warp)
      if (t > tp) u = (t < tp + pause_s) ? pause_at : (t - pause_s) / dur;
    }
    u = std::clamp(u, 0.0, 1.0);
    return u + warp * std::sin(2 * kPi * u) / (2 * kPi);
  }
};

User make_user(const GeneratorConfig& cfg, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> h(1.6, 1.9);
  std::lognormal_distribution<double> tempo(0.0, cfg.user_speed_sd);
  std::lognormal_distribution<double> amp(0.0, cfg.amplitude_sd);
  User u;
  u.h = h(rng);
  u.tempo = tempo(rng);
  for (auto& a : u.amp) a = amp(rng);
  u.wave_cycles = std::uniform_int_distribution<int>(2, 3)(rng) + 0.5;
  return u;
}

Take make_take(const GeneratorConfig& cfg, const User& user, std::mt19937_64& rng, const std::string& name) {
  const auto segs = protocol();
  std::lognormal_distribution<double> speed(0.0, cfg.take_speed_sd);
  std::lognormal_distribution<double> tamp(0.0, cfg.take_amplitude_sd);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, cfg.noise_m);
  std::vector<Timing> tim(segs.size());
  std::vector<double> amp(segs.size(), 1.0);
  double t = 0.0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    auto& tm = tim[i];
    tm.start = t;
    tm.dur = segs[i].nominal_s / (user.tempo * speed(rng));
    tm.warp = (2 * uni(rng) - 1) * cfg.warp;
    const double pp = segs[i].kind == Kind::Trigger ? cfg.gesture_pause_prob : cfg.pause_prob;
    if (uni(rng) < pp) {
      tm.pause_at = 0.25 + 0.5 * uni(rng);
      tm.pause_s = cfg.pause_min_s + (cfg.pause_max_s - cfg.pause_min_s) * uni(rng);
      if (segs[i].kind == Kind::Trigger) tm.pause_s *= 0.4;  // hesitation, not a stop
    }
    if (segs[i].amp_index >= 0) amp[i] = user.amp[static_cast<std::size_t>(segs[i].amp_index)] * tamp(rng);
    t += tm.total();
  }
  std::array<double, 9> drift_phase{};
  std::array<double, 9> drift_freq{};
  for (int k = 0; k < 9; ++k) { drift_phase[k] = 2 * kPi * uni(rng); drift_freq[k] = 0.05 + 0.15 * uni(rng); }
  const double bx0 = 0.05 * (2 * uni(rng) - 1), by0 = 0.05 * (2 * uni(rng) - 1);
  Take take;
  take.name = name;
  take.clip.rate_hz = cfg.rate_hz;
  const auto n = static_cast<std::size_t>(t * cfg.rate_hz);
  std::size_t seg = 0;
  double bx = bx0;
  std::vector<double> seg_bx(segs.size());
  for (std::size_t i = 0; i < segs.size(); ++i) { seg_bx[i] = bx; bx += segs[i].dx; }
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = static_cast<double>(k) / cfg.rate_hz;
    while (seg + 1 < segs.size() && tk >= tim[seg + 1].start) ++seg;
    const double phi = tim[seg].phase(tk - tim[seg].start);
    Body b = segs[seg].pose(phi, seg_bx[seg], by0, user, amp[seg]);
    Vec9 v = b.vec();
    for (int c = 0; c < 9; ++c)
      v(c) += noise(rng) + cfg.drift_m * std::sin(2 * kPi * drift_freq[static_cast<std::size_t>(c)] * tk + drift_phase[static_cast<std::size_t>(c)]);
    if (segs[seg].kind == Kind::Rest) v += Vec9::Constant(0.008 * std::sin(2 * kPi * 0.4 * tk));
    take.clip.frames.push_back({tk, v});
  }
  const double t_last = take.clip.frames.back().t;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (segs[i].kind == Kind::Rest) continue;
    LabelGroup lg;
    lg.name = segs[i].name;
    lg.type = segs[i].kind == Kind::Trigger ? GroupType::Trigger : GroupType::Synchronize;
    lg.start = tim[i].start;
    lg.end = std::min(tim[i].start + tim[i].total(), t_last);
    if (lg.type == GroupType::Synchronize)
      for (double tt = lg.start; tt < lg.end + 0.05; tt += 0.05)
        lg.knots.emplace_back(std::min(tt, lg.end), tim[i].phase(std::min(tt, lg.end) - lg.start));
    take.labels.groups.push_back(std::move(lg));
  }
  return take;
}

}  // namespace

Status validate(const GeneratorConfig& cfg) {
  if (cfg.users < 1 || cfg.users > 1000) return make_error(ErrorCode::InvalidArgument, "users must be in [1, 1000]");
  if (cfg.takes_per_user < 2 || cfg.takes_per_user > 20) return make_error(ErrorCode::InvalidArgument, "takes_per_user must be in [2, 20]");
  if (!(cfg.rate_hz >= 10.0 && cfg.rate_hz <= 1000.0)) return make_error(ErrorCode::InvalidArgument, "rate_hz must be in [10, 1000]");
  if (cfg.warp < 0.0 || cfg.warp > 0.9) return make_error(ErrorCode::InvalidArgument, "warp must be in [0, 0.9]");
  if (cfg.pause_prob < 0.0 || cfg.pause_prob > 1.0 || cfg.gesture_pause_prob < 0.0 || cfg.gesture_pause_prob > 1.0)
    return make_error(ErrorCode::InvalidArgument, "pause probabilities must be in [0, 1]");
  if (cfg.pause_min_s < 0.0 || cfg.pause_max_s < cfg.pause_min_s) return make_error(ErrorCode::InvalidArgument, "need 0 <= pause_min_s <= pause_max_s");
  if (cfg.noise_m < 0.0 || cfg.drift_m < 0.0) return make_error(ErrorCode::InvalidArgument, "noise must be >= 0");
  return {};
}

Result<std::vector<std::vector<Take>>> generate_takes(const GeneratorConfig& cfg) {
  if (auto st = validate(cfg); !st) return st.error();
  std::mt19937_64 rng(cfg.seed);
  std::vector<std::vector<Take>> out;
  for (std::size_t u = 0; u < cfg.users; ++u) {
    const User user = make_user(cfg, rng);
    std::vector<Take> takes;
    for (std::size_t k = 0; k < cfg.takes_per_user; ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "u%02zu_t%zu", u + 1, k + 1);
      takes.push_back(make_take(cfg, user, rng, name));
    }
    out.push_back(std::move(takes));
  }
  return out;
}

}  // namespace hrc::collaboration
