#include "hrc/config/reader.hpp"

#include <fstream>
#include <sstream>

namespace hrc::config {
namespace {

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

// Applies "a.b.c=value": the value is parsed as YAML so that numbers, booleans and lists work.
Status apply_override(YAML::Node& root, const std::string& ov) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0) {
    return make_error(ErrorCode::InvalidArgument, "override '" + ov + "' is not of the form key.path=value");
  }
  const auto parts = split_path(ov.substr(0, eq));
  YAML::Node value;
  try {
    value = YAML::Load(ov.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::InvalidArgument, "override '" + ov + "': " + e.msg);
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsDefined() || next.IsNull()) next = YAML::Node(YAML::NodeType::Map);
    if (!next.IsMap()) {
      return make_error(ErrorCode::InvalidArgument, "override '" + ov + "': '" + parts[i] + "' is not a section");
    }
    chain.back()[parts[i]] = next;
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
  return {};
}

}  // namespace

Result<Reader> Reader::from_string(const std::string& yaml, const std::string& origin,
                                   const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    return make_error(ErrorCode::InvalidArgument,
                      origin + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) return make_error(ErrorCode::InvalidArgument, origin + ": the top level must be a mapping");
  for (const auto& ov : overrides) {
    if (auto st = apply_override(root, ov); !st) return st.error();
  }
  return Reader(root, origin);
}

Result<Reader> Reader::load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return from_string("", "(defaults)", overrides);
  std::ifstream in(file);
  if (!in) return make_error(ErrorCode::NotFound, file.string() + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_string(ss.str(), file.string(), overrides);
}

YAML::Node Reader::find(std::string_view path) {
  read_paths_.insert(std::string(path));
  // yaml-cpp's operator= writes through to the tree: walk with reset(), which rebinds.
  YAML::Node cur;
  cur.reset(root_);
  for (const auto& part : split_path(path)) {
    if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node next = static_cast<const YAML::Node&>(cur)[part];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    cur.reset(next);
  }
  if (cur.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  return cur;
}

std::string Reader::scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  std::stringstream ss;
  ss << n;
  return ss.str();
}

void Reader::fail(std::string_view path, const std::string& what) {
  errors_.push_back(origin_ + ": " + std::string(path) + " " + what);
}

void Reader::read(std::string_view path, bool& out) {
  YAML::Node n = find(path);
  if (!n) return;
  try {
    out = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(path, "'" + scalar_text(n) + "' is not a boolean (true or false)");
  }
}

void Reader::read(std::string_view path, std::string& out) {
  YAML::Node n = find(path);
  if (!n) return;
  if (!n.IsScalar()) {
    fail(path, "must be a string");
    return;
  }
  out = n.Scalar();
}

void Reader::read_choice(std::string_view path, std::string& out, const std::vector<std::string>& allowed) {
  std::string v = out;
  read(path, v);
  for (const auto& a : allowed) {
    if (a == v) {
      out = v;
      return;
    }
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(path, "is '" + v + "', allowed: " + list);
}

void Reader::read(std::string_view path, std::vector<std::string>& out) {
  YAML::Node n = find(path);
  if (!n) return;
  if (!n.IsSequence()) {
    fail(path, "must be a list of strings");
    return;
  }
  std::vector<std::string> v;
  for (const auto& e : n) {
    if (!e.IsScalar()) {
      fail(path, "must be a list of strings");
      return;
    }
    v.push_back(e.Scalar());
  }
  out = std::move(v);
}

void Reader::accept_subtree(std::string_view path) { accepted_prefixes_.insert(std::string(path)); }

void Reader::collect_unknown(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) const {
  for (const auto& kv : n) {
    const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    bool accepted = false;
    for (const auto& p : accepted_prefixes_) accepted = accepted || key == p || key.rfind(p + ".", 0) == 0;
    if (accepted || read_paths_.count(key)) continue;
    if (kv.second.IsMap()) {
      collect_unknown(kv.second, key, out);
    } else {
      out.push_back(key);
    }
  }
}

Status Reader::finish() const {
  std::vector<std::string> errors = errors_;
  std::vector<std::string> unknown;
  collect_unknown(root_, "", unknown);
  for (const auto& k : unknown) errors.push_back(origin_ + ": " + k + " is not a known setting");
  if (errors.empty()) return {};
  std::string msg;
  for (const auto& e : errors) msg += (msg.empty() ? "" : "\n") + e;
  return make_error(ErrorCode::InvalidArgument, msg);
}

}  // namespace hrc::config
