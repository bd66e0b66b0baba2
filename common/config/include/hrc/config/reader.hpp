#pragma once
/// @file reader.hpp
/// Service configuration: a YAML file plus command-line overrides ("--set a.b=value"), read once at
/// startup with typed, range-checked getters. Every problem is collected; finish() reports them all,
/// each naming the file, the field and the allowed range. Unknown keys are errors (typos must not pass).
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "hrc/comm/result.hpp"

namespace hrc::config {

class Reader {
 public:
  /// Reads `file` (empty path: embedded defaults only) and applies `overrides` ("a.b=value").
  static Result<Reader> load(const std::filesystem::path& file, const std::vector<std::string>& overrides);
  /// The same from YAML text; `origin` names it in messages.
  static Result<Reader> from_string(const std::string& yaml, const std::string& origin,
                                    const std::vector<std::string>& overrides = {});

  /// Numeric field in [min, max]; keeps `out` (the default) when absent.
  template <class T>
    requires std::is_arithmetic_v<T> && (!std::is_same_v<T, bool>)
  void read(std::string_view path, T& out, T min = std::numeric_limits<T>::lowest(),
            T max = std::numeric_limits<T>::max()) {
    YAML::Node n = find(path);
    if (!n) return;
    try {
      const T v = n.as<T>();
      if (v < min || v > max) {
        fail(path, "is " + n.Scalar() + ", allowed range " + num(min) + ".." + num(max));
        return;
      }
      out = v;
    } catch (const YAML::Exception&) {
      fail(path, "'" + scalar_text(n) + "' is not a number in " + num(min) + ".." + num(max));
    }
  }
  void read(std::string_view path, bool& out);
  void read(std::string_view path, std::string& out);
  /// String field that must be one of `allowed`.
  void read_choice(std::string_view path, std::string& out, const std::vector<std::string>& allowed);
  /// List of strings.
  void read(std::string_view path, std::vector<std::string>& out);
  /// Marks a whole subtree as known (read by someone else, e.g. a library with its own reader).
  void accept_subtree(std::string_view path);
  /// Records an error found by the caller's own cross-field checks.
  void fail(std::string_view path, const std::string& what);

  /// All errors, plus every key present in the file that nobody read. Empty when all is well.
  Status finish() const;
  const std::string& origin() const { return origin_; }

 private:
  Reader(YAML::Node root, std::string origin) : root_(std::move(root)), origin_(std::move(origin)) {}
  YAML::Node find(std::string_view path);
  static std::string scalar_text(const YAML::Node& n);
  template <class T>
  static std::string num(T v) {
    if constexpr (std::is_floating_point_v<T>) {
      std::string s = std::to_string(v);
      s.erase(s.find_last_not_of('0') + 1);
      if (!s.empty() && s.back() == '.') s.pop_back();
      return s;
    } else {
      return std::to_string(v);
    }
  }
  void collect_unknown(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) const;

  YAML::Node root_;
  std::string origin_;
  std::set<std::string> read_paths_;
  std::set<std::string> accepted_prefixes_;
  std::vector<std::string> errors_;
};

}  // namespace hrc::config
