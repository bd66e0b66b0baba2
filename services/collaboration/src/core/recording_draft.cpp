#include "core/recording_draft.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace hrc::collaboration {

std::string draft_to_json(const RecordingDraft& draft) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : draft.frames.frames) {
    nlohmann::json row = nlohmann::json::array({f.t});
    for (int k = 0; k < 9; ++k) row.push_back(f.v(k));
    frames.push_back(std::move(row));
  }
  return nlohmann::json{{"task", draft.task}, {"robots", draft.robots}, {"frames", std::move(frames)}}.dump();
}

Result<RecordingDraft> draft_from_json(const std::string& text) {
  const auto bad = [](const std::string& what) { return make_error(ErrorCode::Parse, "recording draft: " + what); };
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
  RecordingDraft d;
  if (!j.contains("task") || !j["task"].is_string() || j["task"].get<std::string>().empty())
    return bad("field 'task' must be a non-empty string");
  d.task = j["task"].get<std::string>();
  if (!j.contains("robots") || !j["robots"].is_array() || j["robots"].empty()) return bad("field 'robots' must name a robot");
  for (const auto& r : j["robots"]) {
    if (!r.is_string() || r.get<std::string>().empty()) return bad("field 'robots' holds a value that is not a name");
    d.robots.push_back(r.get<std::string>());
  }
  if (!j.contains("frames") || !j["frames"].is_array()) return bad("field 'frames' must be an array");
  for (std::size_t i = 0; i < j["frames"].size(); ++i) {
    const auto& row = j["frames"][i];
    if (!row.is_array() || row.size() != 10) return bad("frames[" + std::to_string(i) + "] must hold t and 9 values");
    MotionFrame f;
    for (std::size_t k = 0; k < 10; ++k) {
      if (!row[k].is_number() || !std::isfinite(row[k].get<double>()))
        return bad("frames[" + std::to_string(i) + "][" + std::to_string(k) + "] is not a finite number");
      (k == 0 ? f.t : f.v(static_cast<Eigen::Index>(k - 1))) = row[k].get<double>();
    }
    if (!d.frames.frames.empty() && !(f.t > d.frames.frames.back().t))
      return bad("frames[" + std::to_string(i) + "]: times must increase");
    d.frames.frames.push_back(f);
  }
  return d;
}

}  // namespace hrc::collaboration
