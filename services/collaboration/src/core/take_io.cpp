#include "core/take_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace hrc::collaboration {

namespace {

constexpr const char* kFields[] = {"t",      "head_x", "head_y", "head_z",  "left_x",
                                   "left_y", "left_z", "right_x", "right_y", "right_z"};

Error parse_error(const std::string& source, std::size_t line, const std::string& what) {
  return make_error(ErrorCode::Parse, source + ":" + std::to_string(line) + ": " + what);
}

std::string trim_ws(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return std::string(s);
}

}  // namespace

double LabelGroup::progress_at(double t) const {
  if (!knots.empty()) {
    if (t <= knots.front().first) return knots.front().second;
    for (std::size_t k = 1; k < knots.size(); ++k)
      if (t <= knots[k].first) {
        const auto [t0, p0] = knots[k - 1];
        const auto [t1, p1] = knots[k];
        return t1 > t0 ? p0 + (p1 - p0) * (t - t0) / (t1 - t0) : p1;
      }
    return knots.back().second;
  }
  return end > start ? std::clamp((t - start) / (end - start), 0.0, 1.0) : 1.0;
}

Result<MotionClip> parse_take_csv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  if (!std::getline(in, line)) return parse_error(source, 1, "empty file (expected header '" + std::string(kTakeCsvHeader) + "')");
  ++lineno;
  if (trim_ws(line) != kTakeCsvHeader)
    return parse_error(source, 1, "bad header '" + trim_ws(line) + "' (expected '" + kTakeCsvHeader + "')");
  MotionClip clip;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim_ws(line).empty()) continue;
    MotionFrame f;
    std::size_t pos = 0;
    // A frame the tracker lost: its time and nine empty cells (format_take_csv writes them so).
    std::string rest = line.substr(std::min(line.find(','), line.size()));
    std::erase_if(rest, [](unsigned char c) { return std::isspace(c); });
    const bool lost_row = rest == ",,,,,,,,,";
    for (int k = 0; k < 10; ++k) {
      const std::size_t comma = line.find(',', pos);
      if (k < 9 && comma == std::string::npos)
        return parse_error(source, lineno, "field '" + std::string(kFields[k + 1]) + "' missing (expected 10 fields)");
      if (k == 9 && comma != std::string::npos)
        return parse_error(source, lineno, "too many fields (expected 10)");
      const std::string cell = trim_ws(std::string_view(line).substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
      double x = 0.0;
      auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      const bool untracked = k > 0 && lost_row;
      if (untracked) x = std::numeric_limits<double>::quiet_NaN();
      else if (ec != std::errc() || p != cell.data() + cell.size() || !std::isfinite(x))
        return parse_error(source, lineno, "field '" + std::string(kFields[k]) + "': '" + cell +
                                               "' is not a finite number (an untracked frame has all nine coordinates empty)");
      if (k > 0 && !untracked && std::abs(x) > 100.0)
        return parse_error(source, lineno, "field '" + std::string(kFields[k]) + "' = " + cell + " outside [-100, 100] m");
      if (k == 0) f.t = x; else f.v(k - 1) = x;
      pos = comma + 1;
    }
    if (!clip.frames.empty() && !(f.t > clip.frames.back().t))
      return parse_error(source, lineno, "field 't' = " + std::to_string(f.t) + " must be greater than the previous t = " + std::to_string(clip.frames.back().t));
    clip.frames.push_back(f);
  }
  if (clip.frames.size() < 2) return parse_error(source, lineno, "need at least 2 frames");
  clip.rate_hz = static_cast<double>(clip.size() - 1) / clip.duration();
  return clip;
}

std::string format_take_row(const MotionFrame& f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.5f", f.t);
  std::string out = buf;
  if (!f.v.allFinite()) return out + ",,,,,,,,,\n";  // untracked
  for (int k = 0; k < 9; ++k) {
    std::snprintf(buf, sizeof buf, ",%.5f", f.v(k));
    out += buf;
  }
  return out + '\n';
}

std::string format_take_csv(const MotionClip& clip) {
  std::string out = std::string(kTakeCsvHeader) + "\n";
  for (const auto& f : clip.frames) out += format_take_row(f);
  return out;
}

Result<Labels> parse_labels_json(const std::string& text, const std::string& source,
                                 std::optional<std::pair<double, double>> span) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return make_error(ErrorCode::Parse, source + ": not valid JSON");
  if (!j.is_object() || !j.contains("groups") || !j["groups"].is_array())
    return make_error(ErrorCode::Parse, source + ": field 'groups' missing or not an array");
  Labels labels;
  const auto& arr = j["groups"];
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const auto& g = arr[i];
    const std::string where = source + ": groups[" + std::to_string(i) + "]";
    if (!g.is_object()) return make_error(ErrorCode::Parse, where + " is not an object");
    LabelGroup lg;
    if (!g.contains("name") || !g["name"].is_string()) return make_error(ErrorCode::Parse, where + ".name missing or not a string");
    lg.name = g["name"].get<std::string>();
    if (!g.contains("type") || !g["type"].is_string()) return make_error(ErrorCode::Parse, where + ".type missing (allowed: trigger, synchronize)");
    auto type = parse_group_type(g["type"].get<std::string>());
    if (!type || *type == GroupType::Empty) return make_error(ErrorCode::Parse, where + ".type '" + g["type"].get<std::string>() + "' (allowed: trigger, synchronize)");
    lg.type = *type;
    for (const char* key : {"start", "end"}) {
      if (!g.contains(key) || !g[key].is_number()) return make_error(ErrorCode::Parse, where + "." + key + " missing or not a number");
      const double v = g[key].get<double>();
      if (span && (v < span->first - 1e-6 || v > span->second + 1e-6))
        return make_error(ErrorCode::Parse, where + "." + key + " = " + std::to_string(v) + " outside the take [" +
                                                std::to_string(span->first) + ", " + std::to_string(span->second) + "] s");
      (std::string(key) == "start" ? lg.start : lg.end) = v;
    }
    if (!(lg.end > lg.start)) return make_error(ErrorCode::Parse, where + ": end must be greater than start");
    if (g.contains("knots")) {
      for (const auto& k : g["knots"]) {
        if (!k.is_array() || k.size() != 2 || !k[0].is_number() || !k[1].is_number())
          return make_error(ErrorCode::Parse, where + ".knots: expected [[t, progress], ...]");
        lg.knots.emplace_back(k[0].get<double>(), k[1].get<double>());
      }
    }
    for (const auto& o : labels.groups)
      if (lg.start < o.end && o.start < lg.end)
        return make_error(ErrorCode::Parse, where + " ('" + lg.name + "') overlaps '" + o.name + "'");
    labels.groups.push_back(std::move(lg));
  }
  std::sort(labels.groups.begin(), labels.groups.end(), [](auto& a, auto& b) { return a.start < b.start; });
  return labels;
}

std::string format_labels_json(const Labels& labels) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& g : labels.groups) {
    nlohmann::json o{{"name", g.name}, {"type", to_string(g.type)}, {"start", g.start}, {"end", g.end}};
    if (!g.knots.empty()) {
      nlohmann::json k = nlohmann::json::array();
      for (auto [t, p] : g.knots) k.push_back({t, p});
      o["knots"] = k;
    }
    arr.push_back(o);
  }
  return nlohmann::json{{"groups", arr}}.dump(1);
}

Result<std::string> read_text_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return make_error(ErrorCode::Io, file.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Status write_text_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  if (!out) return make_error(ErrorCode::Io, file.string() + ": cannot write");
  out << text;
  if (!out) return make_error(ErrorCode::Io, file.string() + ": write failed");
  return {};
}

Result<MotionClip> read_take_csv(const std::filesystem::path& file) {
  auto text = read_text_file(file);
  if (!text) return text.error();
  return parse_take_csv(*text, file.string());
}

Result<Labels> read_labels_json(const std::filesystem::path& file,
                                std::optional<std::pair<double, double>> span) {
  auto text = read_text_file(file);
  if (!text) return text.error();
  return parse_labels_json(*text, file.string(), span);
}

Result<Take> read_take(const std::filesystem::path& csv, const std::filesystem::path& labels) {
  auto clip = read_take_csv(csv);
  if (!clip) return clip.error();
  auto lab = read_labels_json(labels, std::make_pair(clip->frames.front().t, clip->frames.back().t));
  if (!lab) return lab.error();
  return Take{csv.stem().string(), std::move(*clip), std::move(*lab)};
}

Status write_take(const Take& take, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::Io, dir.string() + ": " + ec.message());
  if (auto st = write_text_file(dir / (take.name + ".csv"), format_take_csv(take.clip)); !st) return st;
  return write_text_file(dir / (take.name + ".json"), format_labels_json(take.labels));
}

Result<TaskSequence> sequence_from_labels(const MotionClip& clip, const Labels& labels,
                                          const std::string& robot) {
  TaskSequence ts(robot);
  std::size_t prev_end = 0;
  for (const auto& lg : labels.groups) {
    // Adjacent labels may share an end point; the later group starts after the earlier one.
    Group g{lg.name, lg.type, std::max(clip.index_at(lg.start), prev_end), clip.index_at(lg.end) + 1};
    if (auto st = ts.add_group(g, clip.size()); !st) return st.error();
    prev_end = g.end;
  }
  return ts;
}

}  // namespace hrc::collaboration
