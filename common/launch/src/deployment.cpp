#include "hrc/launch/deployment.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace hrc::launch {

std::string_view to_string(DdsVendor vendor) {
  return vendor == DdsVendor::FastDds ? "fastdds" : "cyclonedds";
}

std::optional<DdsVendor> parse_dds_vendor(std::string_view text) {
  if (text == "fastdds") return DdsVendor::FastDds;
  if (text == "cyclonedds") return DdsVendor::CycloneDds;
  return std::nullopt;
}

namespace {

/// Variables the launcher sets for every child; `env:` must not override them.
const std::set<std::string> kReserved{"HRC_DDS", "HRC_DOMAIN_ID", "HRC_NAMESPACE", "HRC_DDS_PROFILE",
                                      "HRC_SERVICE_NAME"};
constexpr int kMaxMs = 3'600'000;

bool is_identifier(const std::string& s) {  // [a-z0-9_-]+
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

bool is_namespace(const std::string& s) {  // [A-Za-z0-9_/]+
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) return false;
  return true;
}

bool is_env_name(const std::string& s) {  // [A-Za-z_][A-Za-z0-9_]*
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

/// Collects every validation error of one file, each with its field path and line.
class Validator {
 public:
  explicit Validator(std::string source) : source_(std::move(source)) {}

  void fail(const YAML::Node& at, const std::string& path, const std::string& what) {
    std::string line = at.Mark().line >= 0 ? fmt::format(":{}", at.Mark().line + 1) : "";
    errors_.push_back(fmt::format("{}{}: {}: {}", source_, line, path, what));
  }

  void check_keys(const YAML::Node& map, const std::string& prefix, const std::set<std::string>& allowed) {
    std::string list;
    for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
    for (const auto& kv : map) {
      auto key = kv.first.Scalar();
      if (!allowed.count(key))
        fail(kv.first, join(prefix, key), fmt::format("unknown key (allowed: {})", list));
    }
  }

  /// A scalar string field; `pattern` describes the accepted form for the message.
  template <class Pred>
  std::optional<std::string> string(const YAML::Node& map, const std::string& prefix, const char* key,
                                    bool required, Pred ok, const char* pattern) {
    auto n = map[key];
    auto path = join(prefix, key);
    if (!n) {
      if (required) fail(map, path, fmt::format("required field is missing (expected {})", pattern));
      return std::nullopt;
    }
    if (!n.IsScalar() || !ok(n.Scalar())) {
      fail(n, path, fmt::format("'{}' is not valid (expected {})", describe(n), pattern));
      return std::nullopt;
    }
    return n.Scalar();
  }

  /// An integer field within [lo, hi]; leaves `out` unchanged when absent or invalid.
  void integer(const YAML::Node& map, const std::string& prefix, const char* key, int lo, int hi, int& out) {
    auto n = map[key];
    if (!n) return;
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v) || v < lo || v > hi) {
      fail(n, join(prefix, key), fmt::format("'{}' is out of range (expected an integer in {}..{})",
                                             describe(n), lo, hi));
      return;
    }
    out = v;
  }

  /// A number field within (lo, hi]; leaves `out` unchanged when absent or invalid.
  void number(const YAML::Node& map, const std::string& prefix, const char* key, double lo, double hi,
              double& out) {
    auto n = map[key];
    if (!n) return;
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !(v > lo) || v > hi) {
      fail(n, join(prefix, key),
           fmt::format("'{}' is out of range (expected a number > {:g} and <= {:g})", describe(n), lo, hi));
      return;
    }
    out = v;
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }
  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "<sequence>";
    if (n.IsMap()) return "<mapping>";
    return "<null>";
  }

  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::string source_;
  std::vector<std::string> errors_;
};

const char* kVendors = "one of fastdds | cyclonedds";
const char* kModes = "one of never | on-failure | always";
const char* kIdent = "a name matching [a-z0-9_-]+, at most 64 characters";

auto any_string = [](const std::string& s) { return !s.empty(); };

void parse_vendor(Validator& v, const YAML::Node& map, const std::string& prefix, std::optional<DdsVendor>& out) {
  auto ok = [](const std::string& s) { return parse_dds_vendor(s).has_value(); };
  if (auto s = v.string(map, prefix, "dds", false, ok, kVendors)) out = parse_dds_vendor(*s);
}

void parse_restart(Validator& v, const YAML::Node& n, const std::string& p, RestartPolicy& r) {
  auto ok = [](const std::string& s) { return parse_restart_mode(s).has_value(); };
  if (auto s = v.string(n, p, "restart", false, ok, kModes)) r.mode = *parse_restart_mode(*s);
  v.integer(n, p, "max_restarts", 0, 1000, r.max_restarts);
  double period_s = std::chrono::duration<double>(r.period).count();
  v.number(n, p, "period_s", 0.0, 86400.0, period_s);
  r.period = Millis{static_cast<Millis::rep>(period_s * 1000.0 + 0.5)};
  int initial = static_cast<int>(r.backoff_initial.count());
  int max = static_cast<int>(r.backoff_max.count());
  v.integer(n, p, "backoff_initial_ms", 0, kMaxMs, initial);
  v.integer(n, p, "backoff_max_ms", 0, kMaxMs, max);
  if (max < initial)
    v.fail(n["backoff_max_ms"] ? n["backoff_max_ms"] : n, Validator::join(p, "backoff_max_ms"),
           fmt::format("{} is below backoff_initial_ms {} (expected backoff_initial_ms..{})", max, initial, kMaxMs));
  r.backoff_initial = Millis{initial};
  r.backoff_max = Millis{max};
}

void parse_args(Validator& v, const YAML::Node& n, const std::string& p, std::vector<std::string>& out) {
  auto args = n["args"];
  if (!args) return;
  if (!args.IsSequence()) return v.fail(args, p + ".args", "expected a sequence of strings, e.g. [\"--rate\", \"90\"]");
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!args[i].IsScalar()) v.fail(args[i], fmt::format("{}.args[{}]", p, i), "expected a string");
    else out.push_back(args[i].Scalar());
  }
}

/// `volumes: ["HOST:CONTAINER", "HOST:CONTAINER:ro"]` (read only by --runtime podman).
void parse_volumes(Validator& v, const YAML::Node& n, const std::string& p, std::vector<std::string>& out) {
  auto vols = n["volumes"];
  if (!vols) return;
  const char* expected = "expected HOST:CONTAINER or HOST:CONTAINER:ro|rw, CONTAINER an absolute path";
  if (!vols.IsSequence()) return v.fail(vols, p + ".volumes", std::string("expected a sequence of ") + expected);
  for (std::size_t i = 0; i < vols.size(); ++i) {
    auto path = fmt::format("{}.volumes[{}]", p, i);
    if (!vols[i].IsScalar()) { v.fail(vols[i], path, expected); continue; }
    const auto text = vols[i].Scalar();
    const auto c1 = text.find(':');
    const auto c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
    const auto target = c1 == std::string::npos ? std::string() : text.substr(c1 + 1, c2 == std::string::npos ? c2 : c2 - c1 - 1);
    const auto mode = c2 == std::string::npos ? std::string("rw") : text.substr(c2 + 1);
    if (c1 == 0 || c1 == std::string::npos || target.empty() || target[0] != '/' || (mode != "ro" && mode != "rw"))
      v.fail(vols[i], path, fmt::format("'{}' is not valid ({})", text, expected));
    else out.push_back(text);
  }
}

void parse_env(Validator& v, const YAML::Node& n, const std::string& p, std::map<std::string, std::string>& out) {
  auto env = n["env"];
  if (!env) return;
  if (!env.IsMap()) return v.fail(env, p + ".env", "expected a mapping of NAME: value");
  for (const auto& kv : env) {
    auto key = kv.first.Scalar();
    auto path = p + ".env." + key;
    if (!is_env_name(key)) v.fail(kv.first, path, "not a variable name (expected [A-Za-z_][A-Za-z0-9_]*)");
    else if (kReserved.count(key)) v.fail(kv.first, path, "reserved: the launcher sets it from dds, domain_id, namespace, profile and name");
    else if (!kv.second.IsScalar()) v.fail(kv.second, path, "expected a scalar value");
    else out[key] = kv.second.Scalar();
  }
}

ServiceSpec parse_service(Validator& v, const YAML::Node& n, const std::string& p) {
  ServiceSpec s;
  if (!n.IsMap()) {
    v.fail(n, p, "expected a mapping with at least name and executable");
    return s;
  }
  v.check_keys(n, p, {"name", "executable", "args", "config", "dds", "namespace", "restart", "max_restarts",
                      "period_s", "backoff_initial_ms", "backoff_max_ms", "env", "image", "volumes"});
  s.name = v.string(n, p, "name", true, is_identifier, kIdent).value_or("");
  s.executable = v.string(n, p, "executable", true, any_string, "a program name or path").value_or("");
  parse_args(v, n, p, s.args);
  s.config = v.string(n, p, "config", false, any_string, "a file path");
  parse_vendor(v, n, p, s.dds);
  s.ns = v.string(n, p, "namespace", false, is_namespace, "a namespace matching [A-Za-z0-9_/]+");
  parse_restart(v, n, p, s.restart);
  parse_env(v, n, p, s.env);
  s.image = v.string(n, p, "image", false, any_string, "a container image name");
  parse_volumes(v, n, p, s.volumes);
  return s;
}

void parse_top(Validator& v, const YAML::Node& root, Deployment& d) {
  v.check_keys(root, "", {"name", "dds", "domain_id", "namespace", "profile", "services"});
  d.name = v.string(root, "", "name", true, is_identifier, kIdent).value_or("");
  std::optional<DdsVendor> vendor;
  parse_vendor(v, root, "", vendor);
  d.dds = vendor.value_or(d.dds);
  v.integer(root, "", "domain_id", 0, 232, d.domain_id);
  d.ns = v.string(root, "", "namespace", false, is_namespace, "a namespace matching [A-Za-z0-9_/]+").value_or(d.ns);
  d.profile = v.string(root, "", "profile", false, is_identifier, "a profile name matching [a-z0-9_-]+ (localhost, lan, multihost)")
                  .value_or(d.profile);
  auto services = root["services"];
  if (!services || !services.IsSequence() || services.size() == 0) {
    v.fail(services ? services : root, "services", "expected a non-empty sequence of services");
    return;
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < services.size(); ++i) {
    auto p = fmt::format("services[{}]", i);
    auto s = parse_service(v, services[i], p);
    if (!s.name.empty() && !seen.insert(s.name).second)
      v.fail(services[i]["name"], p + ".name", fmt::format("'{}' is not unique (service names must differ)", s.name));
    d.services.push_back(std::move(s));
  }
}

}  // namespace

Result<Deployment> parse_deployment(std::string_view yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    return Error{fmt::format("{}:{}: invalid YAML: {}", source, e.mark.line + 1, e.msg)};
  }
  Validator v(source);
  Deployment d;
  d.source = source;
  if (!root.IsMap()) v.fail(root, "<root>", "expected a mapping with name and services");
  else parse_top(v, root, d);
  if (!v.errors().empty()) {
    std::string msg;
    for (const auto& e : v.errors()) msg += (msg.empty() ? "" : "\n") + e;
    return Error{msg};
  }
  return d;
}

Result<Deployment> load_deployment(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return Error{fmt::format("{}: cannot read the deployment file", file.string())};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_deployment(ss.str(), file.string());
}

}  // namespace hrc::launch
