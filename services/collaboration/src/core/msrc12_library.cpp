#include "core/msrc12_library.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "core/dtw.hpp"

namespace hrc::collaboration {

Result<Msrc12Library> build_msrc12_library(const std::vector<const Msrc12Sequence*>& sequences,
                                           const Msrc12Protocol& pr) {
  Msrc12Library lib;
  for (const auto* s : sequences) {
    const MotionClip centred = pr.centre_tau_s > 0.0 ? body_centred(s->clip, pr.centre_tau_s) : s->clip;
    const auto features = msrc12_trigger_features(centred, pr);
    if (!features) return features.error();
    for (const auto& rg : msrc12_template_ranges(*features, s->action_points, pr)) {
      Msrc12LibraryEntry e{s->person, s->gesture, {}, s->id};
      for (std::size_t i = rg.begin; i < rg.end; ++i) e.frames.push_back(features->frames[i].v);
      lib.entries.push_back(std::move(e));
    }
  }
  return lib;
}

Eigen::Matrix<double, 9, 9> gesture_prior(const Msrc12Library& library, int gesture, const std::string& exclude_person) {
  const auto key = std::make_pair(gesture, exclude_person);
  if (auto it = library.prior_memo.find(key); it != library.prior_memo.end()) return it->second;
  Eigen::Matrix<double, 9, 9> q = Eigen::Matrix<double, 9, 9>::Zero();
  std::size_t n = 0;
  for (const auto& e : library.entries) {
    if (e.gesture != gesture || e.person == exclude_person || e.frames.empty()) continue;
    Vec9 mean = Vec9::Zero();
    for (const auto& v : e.frames) mean += v;
    mean /= static_cast<double>(e.frames.size());
    for (const auto& v : e.frames) q += (v - mean) * (v - mean).transpose();
    n += e.frames.size();
  }
  if (n > 0) q /= static_cast<double>(n);
  library.prior_memo.emplace(key, q);
  return q;
}

namespace {

/// The entry projected, and its length-normalised DTW distance to the nearest own template.
std::pair<std::vector<Vec2>, double> projected(const Msrc12LibraryEntry& e, const PcaProjection& projection,
                                               const std::vector<std::vector<Vec2>>& own) {
  std::vector<Vec2> c;
  c.reserve(e.frames.size());
  for (const auto& v : e.frames) c.push_back(projection.project(v));
  double d = std::numeric_limits<double>::infinity();
  for (const auto& o : own)
    if (!o.empty()) d = std::min(d, dtw_distance(c, o) / static_cast<double>(c.size() + o.size()));
  return {std::move(c), d};
}

}  // namespace

std::vector<std::vector<Vec2>> nearest_library_curves(const Msrc12Library& library, int gesture,
                                                      const std::string& exclude_person,
                                                      const PcaProjection& projection,
                                                      const std::vector<std::vector<Vec2>>& own, std::size_t m) {
  if (m == 0 || own.empty()) return {};
  struct Best { double d = std::numeric_limits<double>::infinity(); std::vector<Vec2> curve; };
  std::map<std::string, Best> per_person;
  for (const auto& e : library.entries) {
    if (e.gesture != gesture || e.person == exclude_person || e.frames.size() < 2) continue;
    auto [c, d] = projected(e, projection, own);
    auto& b = per_person[e.person];
    if (d < b.d) { b.d = d; b.curve = std::move(c); }
  }
  std::vector<const Best*> order;
  for (const auto& [person, b] : per_person) order.push_back(&b);
  std::stable_sort(order.begin(), order.end(), [](const Best* x, const Best* y) { return x->d < y->d; });
  std::vector<std::vector<Vec2>> out;
  for (std::size_t i = 0; i < order.size() && i < m; ++i) out.push_back(order[i]->curve);
  return out;
}

std::vector<std::vector<Vec2>> nearest_own_curves(const Msrc12Library& library, int gesture, const std::string& person,
                                                  const std::string& author, const std::string& act,
                                                  const PcaProjection& projection,
                                                  const std::vector<std::vector<Vec2>>& own, std::size_t m) {
  if (m == 0 || own.empty()) return {};
  std::vector<std::pair<std::vector<Vec2>, double>> found;
  for (const auto& e : library.entries)
    if (e.gesture == gesture && e.person == person && e.sequence != author && e.sequence != act && e.frames.size() >= 2)
      found.push_back(projected(e, projection, own));
  std::stable_sort(found.begin(), found.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  std::vector<std::vector<Vec2>> out;
  for (std::size_t i = 0; i < found.size() && i < m; ++i) out.push_back(std::move(found[i].first));
  return out;
}

}  // namespace hrc::collaboration
