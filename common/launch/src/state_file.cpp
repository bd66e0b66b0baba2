#include "hrc/launch/state_file.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

namespace hrc::launch {

namespace fs = std::filesystem;
using nlohmann::json;

const ServiceState* LaunchState::find(std::string_view name) const {
  for (const auto& s : services)
    if (s.name == name) return &s;
  return nullptr;
}

fs::path default_state_file(const std::string& name, const char* xdg_runtime_dir, unsigned uid) {
  auto file = "launch-" + name + ".json";
  if (xdg_runtime_dir && *xdg_runtime_dir) return fs::path(xdg_runtime_dir) / "hrc" / file;
  return fs::path("/tmp") / fmt::format("hrc-{}", uid) / file;
}

std::string to_json(const LaunchState& st) {
  json services = json::array();
  for (const auto& s : st.services)
    services.push_back({{"name", s.name}, {"pid", s.pid}, {"vendor", s.vendor}, {"restarts", s.restarts},
                        {"status", s.status}});
  json j{{"deployment", st.deployment}, {"launcher_pid", st.launcher_pid}, {"active", st.active},
         {"services", services}};
  return j.dump(2) + "\n";
}

Result<LaunchState> parse_state(std::string_view text, const std::string& source) {
  try {
    auto j = json::parse(text);
    LaunchState st;
    st.deployment = j.at("deployment").get<std::string>();
    st.launcher_pid = j.at("launcher_pid").get<int>();
    st.active = j.value("active", true);
    for (const auto& s : j.at("services"))
      st.services.push_back({s.at("name").get<std::string>(), s.at("pid").get<int>(),
                             s.at("vendor").get<std::string>(), s.at("restarts").get<int>(),
                             s.at("status").get<std::string>()});
    return st;
  } catch (const json::exception& e) {
    return Error{fmt::format("{}: not a launcher state file: {}", source, e.what())};
  }
}

Status write_state_file(const fs::path& file, const LaunchState& state) {
  std::error_code ec;
  if (file.has_parent_path() && !fs::exists(file.parent_path())) {
    fs::create_directories(file.parent_path(), ec);
    if (!ec) fs::permissions(file.parent_path(), fs::perms::owner_all, ec);
    if (ec) return Error{fmt::format("{}: cannot create directory: {}", file.parent_path().string(), ec.message()), 1};
  }
  auto tmp = file;
  tmp += fmt::format(".{}.tmp", ::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << to_json(state);
    if (!out) return Error{fmt::format("{}: cannot write the state file", tmp.string()), 1};
  }
  fs::rename(tmp, file, ec);
  if (ec) return Error{fmt::format("{}: cannot replace the state file: {}", file.string(), ec.message()), 1};
  return Ok{};
}

Result<LaunchState> read_state_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Error{fmt::format("{}: cannot read the state file (is the launcher running?)", file.string()), 3};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_state(ss.str(), file.string());
}

}  // namespace hrc::launch
