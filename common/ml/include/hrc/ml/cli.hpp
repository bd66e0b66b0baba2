#pragma once
/// @file cli.hpp
/// Minimal option parser shared by the learning tools: `cmd --key v1 v2 --flag ...`.
/// Each option collects the values that follow it up to the next `--option`.

#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrc::ml {

/// Parsed command line: a sub-command and options with zero or more values.
class CommandLine {
 public:
  CommandLine(int argc, char** argv) {
    int i = 1;
    if (i < argc && std::string(argv[i]).rfind("--", 0) != 0) command_ = argv[i++];
    std::string key;
    for (; i < argc; ++i) {
      std::string a = argv[i];
      if (a.rfind("--", 0) == 0) {
        key = a.substr(2);
        opts_[key];
      } else if (key.empty()) {
        throw std::invalid_argument("unexpected argument '" + a + "'");
      } else {
        opts_[key].push_back(a);
      }
    }
  }
  [[nodiscard]] const std::string& command() const { return command_; }
  [[nodiscard]] bool has(const std::string& k) const { return opts_.count(k) > 0; }
  [[nodiscard]] std::vector<std::string> values(const std::string& k) const {
    auto it = opts_.find(k);
    return it == opts_.end() ? std::vector<std::string>{} : it->second;
  }
  /// The single value of k, or def when absent; throws when present without a value.
  [[nodiscard]] std::string get(const std::string& k, const std::string& def = "") const {
    auto it = opts_.find(k);
    if (it == opts_.end()) return def;
    if (it->second.empty()) throw std::invalid_argument("option --" + k + " needs a value");
    return it->second.front();
  }
  /// The value of k, required.
  [[nodiscard]] std::string require(const std::string& k) const {
    if (!has(k)) throw std::invalid_argument("missing option --" + k);
    return get(k);
  }
  [[nodiscard]] double number(const std::string& k, double def) const {
    return has(k) ? std::stod(get(k)) : def;
  }

 private:
  std::string command_;
  std::map<std::string, std::vector<std::string>> opts_;
};

}  // namespace hrc::ml
