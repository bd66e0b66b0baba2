#include "hrc/ml/plot.hpp"

#include <cstdlib>
#include <sys/wait.h>
#include <vector>

namespace hrc::ml {

namespace {
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) { if (c == '\'') q += "'\\''"; else q += c; }
  return q + "'";
}
}  // namespace

PlotOutcome plot_confusion_matrix(const std::filesystem::path& report_json,
                                  const std::filesystem::path& png) {
  return plot_with_script("confusion_matrix.py", report_json, png);
}

PlotOutcome plot_with_script(const std::string& script_name, const std::filesystem::path& report_json,
                             const std::filesystem::path& png) {
  const std::filesystem::path script = std::filesystem::path(HRC_SOURCE_DIR) / "tools/plot" / script_name;
  std::vector<std::string> pythons;
  if (const char* env = std::getenv("HRC_PYTHON")) pythons.emplace_back(env);
  pythons.emplace_back("python3");
  pythons.emplace_back("/usr/bin/python3");
  PlotOutcome out;
  for (const auto& py : pythons) {
    const std::string cmd = quote(py) + " " + quote(script.string()) + " " + quote(report_json.string()) +
                            " " + quote(png.string()) + " 2>/dev/null";
    const int rc = std::system(cmd.c_str());
    if (rc == 0) return {true, ""};
    out.message = "'" + cmd + "' failed (exit " + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) +
                  "; exit 3 means matplotlib is missing)";
  }
  return out;
}

}  // namespace hrc::ml
