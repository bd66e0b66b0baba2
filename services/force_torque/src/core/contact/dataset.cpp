#include "contact/dataset.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace hrc::force_torque {

namespace {

std::size_t label_index(const std::string& name, const std::filesystem::path& file, std::size_t line) {
  const auto& names = contact_class_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  throw std::runtime_error(file.string() + ":" + std::to_string(line) + ": unknown label '" + name + "'");
}

}  // namespace

std::vector<LabelledWindow> load_windows_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open contact data file '" + file.string() + "'");
  std::string line;
  std::getline(in, line);  // header
  std::map<long, LabelledWindow> windows;
  std::vector<long> order;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (cells.size() != 3 + kChannels) {
      throw std::runtime_error(file.string() + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(3 + kChannels) + " columns, found " + std::to_string(cells.size()));
    }
    const long id = std::stol(cells[0]);
    auto [it, inserted] = windows.try_emplace(id);
    if (inserted) {
      order.push_back(id);
      it->second.user = file.stem().string();
      it->second.label = label_index(cells.back(), file, line_no);
    }
    for (std::size_t c = 0; c < kChannels; ++c) it->second.data.push_back(std::stof(cells[2 + c]));
    ++it->second.steps;
  }
  std::vector<LabelledWindow> out;
  out.reserve(order.size());
  for (long id : order) out.push_back(std::move(windows[id]));
  return out;
}

std::vector<LabelledWindow> load_windows(const std::vector<std::filesystem::path>& files) {
  std::vector<LabelledWindow> all;
  for (const auto& f : files) {
    auto w = load_windows_csv(f);
    all.insert(all.end(), std::make_move_iterator(w.begin()), std::make_move_iterator(w.end()));
  }
  return all;
}

Recording load_recording_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open recording '" + file.string() + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("invalid JSON in '" + file.string() + "': " + e.what());
  }
  static const char* keys[12] = {"j0", "j1", "j2", "j3", "j4", "j5", "fx", "fy", "fz", "mx", "my", "mz"};
  Recording rec;
  rec.name = file.stem().string();
  if (!j.contains("timestamp")) throw std::runtime_error(file.string() + ": missing field 'timestamp'");
  rec.t = j["timestamp"].get<std::vector<double>>();
  rec.samples.resize(rec.t.size());
  for (std::size_t k = 0; k < 12; ++k) {
    if (!j.contains(keys[k]) || j[keys[k]].size() != rec.t.size()) {
      throw std::runtime_error(file.string() + ": field '" + keys[k] + "' missing or of wrong length");
    }
    for (std::size_t i = 0; i < rec.t.size(); ++i) rec.samples[i][k] = j[keys[k]][i].get<float>();
  }
  return rec;
}

Recording resample(const Recording& rec, double rate_hz) {
  Recording out;
  out.name = rec.name;
  if (rec.t.size() < 2) return rec;
  const double dt = 1.0 / rate_hz;
  std::size_t k = 0;
  for (double t = rec.t.front(); t <= rec.t.back(); t += dt) {
    while (k + 2 < rec.t.size() && rec.t[k + 1] < t) ++k;
    const double span = rec.t[k + 1] - rec.t[k];
    const double a = span > 0 ? std::clamp((t - rec.t[k]) / span, 0.0, 1.0) : 0.0;
    SensorSample s{};
    for (std::size_t c = 0; c < s.size(); ++c) {
      s[c] = static_cast<float>((1 - a) * rec.samples[k][c] + a * rec.samples[k + 1][c]);
    }
    out.t.push_back(t);
    out.samples.push_back(s);
  }
  return out;
}

}  // namespace hrc::force_torque
