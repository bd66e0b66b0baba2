#include "core/authoring_args.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/performance_locator.hpp"

namespace hrc::collaboration {

namespace {

Error arg_error(const std::string& key, const std::string& what) {
  return make_error(ErrorCode::InvalidArgument, "argument '" + key + "' " + what);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// A whole string as a finite number.
bool to_finite(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(v);
}

}  // namespace

Result<double> arg_number(const AuthoringArgs& args, const std::string& key) {
  auto it = args.find(key);
  if (it == args.end()) return make_error(ErrorCode::InvalidArgument, "missing argument '" + key + "'");
  double v = 0;
  if (!to_finite(it->second, v)) return arg_error(key, "is not a number: '" + it->second + "'");
  return v;
}

Result<std::size_t> arg_index(const AuthoringArgs& args, const std::string& key) {
  auto v = arg_number(args, key);
  if (!v) return v.error();
  if (*v < 0 || *v != std::floor(*v) || *v > 1e9) return arg_error(key, "must be a non-negative integer");
  return static_cast<std::size_t>(*v);
}

Result<std::vector<std::string>> parse_robots(const AuthoringArgs& args, std::vector<std::string> defaults) {
  if (auto it = args.find("robots"); it != args.end()) defaults = split(it->second, ',');
  if (defaults.empty()) return arg_error("robots", "names no robot");
  return defaults;
}

Result<std::size_t> parse_robot_index(const AuthoredTask& task, const AuthoringArgs& args) {
  const auto it = args.find("robot");
  if (it == args.end()) return std::size_t{0};
  return find_robot(task, it->second);
}

Result<std::pair<std::size_t, std::size_t>> parse_frame_range(const MotionClip& clip, const AuthoringArgs& args) {
  if (args.count("begin") || args.count("end")) {
    auto b = arg_index(args, "begin"), e = arg_index(args, "end");
    if (!b) return b.error();
    if (!e) return e.error();
    return std::pair{*b, *e};
  }
  auto s = arg_number(args, "start_s"), e = arg_number(args, "end_s");
  if (!s) return s.error();
  if (!e) return e.error();
  if (clip.empty()) return make_error(ErrorCode::EmptyClip, "the clip is empty");
  const double t0 = clip.frames.front().t, t1 = clip.frames.back().t;
  if (*s < t0 - 1e-9 || *e > t1 + 1e-9 || *s >= *e)
    return make_error(ErrorCode::OutOfRange, "time range [" + std::to_string(*s) + ", " + std::to_string(*e) +
                                                 "] s is not inside the clip [" + std::to_string(t0) + ", " +
                                                 std::to_string(t1) + "] s");
  return std::pair{clip.index_at(*s), clip.index_at(*e) + 1};
}

Result<Group> parse_group(const MotionClip& clip, const AuthoringArgs& args) {
  std::string type = "trigger";
  if (auto it = args.find("type"); it != args.end()) type = it->second;
  auto gt = parse_group_type(type);
  if (!gt || *gt == GroupType::Empty) return arg_error("type", "must be trigger or synchronize, not '" + type + "'");
  auto range = parse_frame_range(clip, args);
  if (!range) return range.error();
  std::string name = "group_" + std::to_string(range->first);
  if (auto it = args.find("name"); it != args.end()) name = it->second;
  return Group{name, *gt, range->first, range->second};
}

namespace {

/// `key` in (0, max_s] seconds, or `absent` when the command does not give it.
Result<double> arg_seconds(const AuthoringArgs& args, const std::string& key, double max_s, double absent) {
  if (!args.count(key)) return absent;
  auto v = arg_number(args, key);
  if (!v) return v.error();
  if (*v <= 0 || *v > max_s)
    return arg_error(key, "is " + args.at(key) + ", allowed range (0, " + std::to_string(static_cast<int>(max_s)) + "] s");
  return *v;
}

}  // namespace

Result<double> parse_action_duration(const Group& group, double clip_rate_hz, const AuthoringArgs& args) {
  const double own = group.type == GroupType::Synchronize ? static_cast<double>(group.size() - 1) / clip_rate_hz : 1.0;
  return arg_seconds(args, "duration_s", kMaxActionDurationS, own);
}

Result<double> parse_teach_window(const AuthoringArgs& args) {
  return arg_seconds(args, "within", kTeachMaxSearchSeconds, kTeachSearchSeconds);
}

Result<RobotClip> parse_robot_clip(const AuthoringArgs& args, double duration_s) {
  auto it = args.find("waypoints");
  if (it == args.end()) return make_error(ErrorCode::InvalidArgument, "missing argument 'waypoints' (\"q,q,..;q,q,..\")");
  RobotClip rc;
  if (auto c = args.find("command"); c != args.end()) rc.command = c->second;
  const auto rows = split(it->second, ';');
  if (rows.size() < 2) return arg_error("waypoints", "needs at least 2 waypoints");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto cols = split(rows[k], ',');
    const auto dim = rc.q.empty() ? cols.size() : static_cast<std::size_t>(rc.q.front().size());
    if (cols.size() != dim)
      return arg_error("waypoints", "has " + std::to_string(cols.size()) + " joints in waypoint " + std::to_string(k) +
                                        " but " + std::to_string(dim) + " in waypoint 0");
    Eigen::VectorXd q(static_cast<Eigen::Index>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j)
      if (!to_finite(cols[j], q(static_cast<Eigen::Index>(j))))
        return arg_error("waypoints", "has a bad number '" + cols[j] + "' in waypoint " + std::to_string(k));
    rc.t.push_back(duration_s * static_cast<double>(k) / static_cast<double>(rows.size() - 1));
    rc.q.push_back(std::move(q));
  }
  return rc;
}

}  // namespace hrc::collaboration
