#pragma once
/// @file cli.hpp
/// Minimal option parser shared by the learning tools: `cmd --key v1 v2 --flag ...`.
/// Each option collects the values that follow it up to the next `--option`.

#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>
#include <utility>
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

/// The main() of a learning tool: parses the command line, prints `help` for no command (exit 2) or
/// --help (exit 0), runs the named sub-command, and turns an exception into "<tool>: error: ..." (exit 1).
inline int run_subcommands(int argc, char** argv, const char* tool, const char* help,
                           const std::vector<std::pair<std::string, std::function<int(const CommandLine&)>>>& commands) {
  try {
    const CommandLine cl(argc, argv);
    if (cl.command().empty() || cl.command() == "help" || cl.has("help")) {
      std::cout << help;
      return cl.command().empty() && !cl.has("help") ? 2 : 0;
    }
    for (const auto& [name, run] : commands) {
      if (cl.command() == name) return run(cl);
    }
    std::cerr << "unknown command '" << cl.command() << "'\n" << help;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace hrc::ml
