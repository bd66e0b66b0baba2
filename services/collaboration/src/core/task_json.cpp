#include "core/task_json.hpp"

#include <nlohmann/json.hpp>

namespace hrc::collaboration {

using nlohmann::json;

namespace {

constexpr const char* kSchema = "hrc.collaboration.task/1";

json vec_to_json(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

json clip_to_json(const RobotClip& c) {
  json q = json::array();
  for (const auto& v : c.q) q.push_back(vec_to_json(v));
  return {{"command", c.command}, {"t", c.t}, {"q", q}};
}

Error field_error(const std::string& field, const std::string& what) {
  return make_error(ErrorCode::Parse, "task json: " + field + ": " + what);
}

Result<RobotClip> clip_from_json(const json& j, const std::string& where) {
  RobotClip c;
  if (!j.is_object() || !j.contains("t") || !j.contains("q")) return field_error(where, "expected {command, t, q}");
  c.command = j.value("command", "");
  for (const auto& t : j["t"]) {
    if (!t.is_number()) return field_error(where + ".t", "not a number");
    c.t.push_back(t.get<double>());
  }
  for (const auto& q : j["q"]) {
    if (!q.is_array()) return field_error(where + ".q", "not an array");
    Eigen::VectorXd v(static_cast<Eigen::Index>(q.size()));
    for (std::size_t k = 0; k < q.size(); ++k) {
      if (!q[k].is_number()) return field_error(where + ".q", "not a number");
      v(static_cast<Eigen::Index>(k)) = q[k].get<double>();
    }
    c.q.push_back(std::move(v));
  }
  if (auto st = validate(c); !st) return field_error(where, st.error().message);
  return c;
}

Status parse_clip(const json& j, MotionClip& clip) {
  if (!j.is_object() || !j.contains("rate_hz") || !j.contains("frames") || !j["frames"].is_array())
    return field_error("clip", "expected {rate_hz, frames}");
  if (!j["rate_hz"].is_number() || !(j["rate_hz"].get<double>() > 0.0)) return field_error("clip.rate_hz", "must be > 0");
  clip.rate_hz = j["rate_hz"].get<double>();
  const auto& fr = j["frames"];
  for (std::size_t i = 0; i < fr.size(); ++i) {
    if (!fr[i].is_array() || fr[i].size() != 10)
      return field_error("clip.frames[" + std::to_string(i) + "]", "expected [t, 9 values]");
    MotionFrame f;
    for (std::size_t k = 0; k < 10; ++k) {
      if (!fr[i][k].is_number()) return field_error("clip.frames[" + std::to_string(i) + "]", "not a number");
      const double x = fr[i][k].get<double>();
      if (k == 0) f.t = x; else f.v(static_cast<Eigen::Index>(k - 1)) = x;
    }
    clip.frames.push_back(f);
  }
  if (auto st = validate(clip); !st) return field_error("clip", st.error().message);
  return {};
}

// A Trigger group's example: an array of frames of 9 numbers (no timestamps: the clip's rate).
Result<std::vector<Vec9>> example_from_json(const json& ex, const std::string& where) {
  if (!ex.is_array()) return field_error(where, "expected an array of frames [9 values]");
  std::vector<Vec9> frames;
  for (std::size_t f = 0; f < ex.size(); ++f) {
    const std::string fw = where + "[" + std::to_string(f) + "]";
    if (!ex[f].is_array() || ex[f].size() != 9) return field_error(fw, "expected 9 values");
    Vec9 v;
    for (std::size_t k = 0; k < 9; ++k) {
      if (!ex[f][k].is_number()) return field_error(fw, "not a number");
      v(static_cast<Eigen::Index>(k)) = ex[f][k].get<double>();
    }
    frames.push_back(v);
  }
  return frames;
}

Result<TaskSequence> parse_robot(const json& r, std::size_t i, const MotionClip& clip) {
  const std::string where = "robots[" + std::to_string(i) + "]";
  if (!r.is_object() || !r.contains("robot") || !r["robot"].is_string()) return field_error(where + ".robot", "missing");
  TaskSequence ts(r["robot"].get<std::string>());
  for (const auto& g : r.value("groups", json::array())) {
    if (!g.is_object() || !g.contains("begin") || !g.contains("end") || !g.contains("type") ||
        !g["begin"].is_number_unsigned() || !g["end"].is_number_unsigned() || !g["type"].is_string())
      return field_error(where + ".groups", "expected {name, type, begin, end}");
    auto type = parse_group_type(g["type"].get<std::string>());
    if (!type) return field_error(where + ".groups.type", type.error().message);
    Group grp{g.value("name", ""), *type, g["begin"].get<std::size_t>(), g["end"].get<std::size_t>()};
    if (auto st = ts.add_group(grp, clip.size()); !st) return field_error(where + ".groups", st.error().message);
    if (!g.contains("examples")) continue;
    const std::string gw = where + ".groups[" + grp.name + "].examples";
    if (!g["examples"].is_array()) return field_error(gw, "expected an array of examples");
    std::size_t index = 0;  // where add_group put it (groups are kept sorted)
    while (ts.groups()[index].begin != grp.begin) ++index;
    for (std::size_t e = 0; e < g["examples"].size(); ++e) {
      const std::string ew = gw + "[" + std::to_string(e) + "]";
      auto frames = example_from_json(g["examples"][e], ew);
      if (!frames) return frames.error();
      if (auto st = ts.add_example(index, std::move(*frames), clip.rate_hz); !st) return field_error(ew, st.error().message);
    }
  }
  for (const auto& a : r.value("actions", json::array())) {
    if (!a.is_object() || !a.contains("group") || !a["group"].is_number_unsigned())
      return field_error(where + ".actions", "expected {group, clip}");
    auto c = clip_from_json(a.value("clip", json::object()), where + ".actions.clip");
    if (!c) return c.error();
    if (auto st = ts.assign_action(a["group"].get<std::size_t>(), std::move(*c), clip.rate_hz); !st)
      return field_error(where + ".actions", st.error().message);
  }
  return ts;
}

}  // namespace

std::string task_to_json(const AuthoredTask& task) {
  json frames = json::array();
  for (const auto& f : task.clip.frames) {
    json row = json::array({f.t});
    for (int k = 0; k < 9; ++k) row.push_back(f.v(k));
    frames.push_back(row);
  }
  json robots = json::array();
  for (const auto& ts : task.robots) {
    json groups = json::array();
    for (const auto& g : ts.groups()) {
      json jg{{"name", g.name}, {"type", to_string(g.type)}, {"begin", g.begin}, {"end", g.end}};
      if (!g.examples.empty()) {
        json ex = json::array();
        for (const auto& e : g.examples) {
          json rows = json::array();
          for (const auto& v : e) rows.push_back(std::vector<double>(v.data(), v.data() + 9));
          ex.push_back(std::move(rows));
        }
        jg["examples"] = std::move(ex);
      }
      groups.push_back(std::move(jg));
    }
    json actions = json::array();
    for (const auto& [idx, c] : ts.actions()) actions.push_back({{"group", idx}, {"clip", clip_to_json(c)}});
    robots.push_back({{"robot", ts.robot()}, {"groups", groups}, {"actions", actions}});
  }
  json j{{"schema", kSchema},
         {"name", task.name},
         {"clip", {{"rate_hz", task.clip.rate_hz}, {"frames", frames}}},
         {"robots", robots},
         {"current_group", task.current_group}};
  if (task.max_speedup) j["trigger"] = {{"max_speedup", *task.max_speedup}};
  return j.dump();
}

namespace {
Result<AuthoredTask> parse_task(const std::string& text);
}  // namespace

Result<AuthoredTask> task_from_json(const std::string& text) {
  try {
    return parse_task(text);
  } catch (const json::exception& e) {  // wrong JSON types in optional fields
    return field_error("(root)", e.what());
  }
}

namespace {
Result<AuthoredTask> parse_task(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return field_error("(root)", "not valid JSON");
  if (!j.is_object() || j.value("schema", "") != kSchema)
    return field_error("schema", std::string("expected \"") + kSchema + "\"");
  AuthoredTask task;
  task.name = j.value("name", "");
  if (!j.contains("clip")) return field_error("clip", "missing");
  if (auto st = parse_clip(j["clip"], task.clip); !st) return st.error();
  const auto robots = j.value("robots", json::array());
  for (std::size_t i = 0; i < robots.size(); ++i) {
    auto ts = parse_robot(robots[i], i, task.clip);
    if (!ts) return ts.error();
    task.robots.push_back(std::move(*ts));
  }
  for (const auto& c : j.value("current_group", json::array())) {
    if (!c.is_number_unsigned()) return field_error("current_group", "expected non-negative integers");
    task.current_group.push_back(c.get<std::size_t>());
  }
  if (!task.current_group.empty() && task.current_group.size() != task.robots.size())
    return field_error("current_group", "needs one entry per robot");
  if (j.contains("trigger")) {  // optional per-task trigger parameters
    const auto& tr = j["trigger"];
    if (!tr.is_object()) return field_error("trigger", "expected an object {max_speedup}");
    for (const auto& [k, v] : tr.items())
      if (k != "max_speedup") return field_error("trigger." + k, "unknown field (allowed: max_speedup)");
    if (tr.contains("max_speedup")) {
      const auto& v = tr["max_speedup"];
      constexpr const char* range = "must be an integer, 0 (off) or in [1, 10]";
      if (!v.is_number_integer()) return field_error("trigger.max_speedup", range);
      const auto r = v.get<long long>();
      if (r < 0 || r > 10) return field_error("trigger.max_speedup", std::string("is ") + std::to_string(r) + ", " + range);
      task.max_speedup = static_cast<int>(r);
    }
  }
  return task;
}

}  // namespace

}  // namespace hrc::collaboration
