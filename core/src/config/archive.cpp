#include "apnav/config/archive.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"

namespace apnav::config {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string describe_value(const Node& n) {
  switch (n.type()) {
    case Node::Type::kNull: return "null";
    case Node::Type::kScalar:
      return n.quoted() ? "the string \"" + n.value() + "\"" : "'" + n.value() + "'";
    case Node::Type::kSequence: return "a list";
    case Node::Type::kMap: return "a map";
  }
  return "?";
}

}  // namespace

// ---------------------------------------------------------------- Range
bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (min && (min_exclusive ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_exclusive ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

namespace {
// Shortest text of a bound, without the ".0" that format_double keeps for YAML.
std::string bound_text(double v) {
  std::string s = format_double(v);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}
}  // namespace

std::string Range::describe() const {
  if (min && max)
    return std::string("in ") + (min_exclusive ? "(" : "[") + bound_text(*min) + ", " + bound_text(*max) +
           (max_exclusive ? ")" : "]");
  if (min) return std::string(min_exclusive ? "> " : ">= ") + bound_text(*min);
  if (max) return std::string(max_exclusive ? "< " : "<= ") + bound_text(*max);
  return {};
}

// ---------------------------------------------------------------- scalars
std::optional<bool> parse_bool(const Node& n) {
  if (!n.is_scalar() || n.quoted()) return std::nullopt;
  const std::string& v = n.value();
  if (v == "true" || v == "True" || v == "TRUE") return true;
  if (v == "false" || v == "False" || v == "FALSE") return false;
  return std::nullopt;
}

std::optional<std::int64_t> parse_int(const Node& n) {
  if (!n.is_scalar() || n.quoted()) return std::nullopt;
  const std::string& v = n.value();
  const char* begin = v.data() + (v.size() > 1 && v[0] == '+' ? 1 : 0);
  std::int64_t out = 0;
  auto [ptr, ec] = std::from_chars(begin, v.data() + v.size(), out);
  if (ec != std::errc() || ptr != v.data() + v.size() || v.empty()) return std::nullopt;
  return out;
}

std::optional<double> parse_double(const Node& n) {
  if (!n.is_scalar() || n.quoted()) return std::nullopt;
  const std::string& v = n.value();
  if (v == ".inf" || v == ".Inf" || v == "+.inf") return std::numeric_limits<double>::infinity();
  if (v == "-.inf" || v == "-.Inf") return -std::numeric_limits<double>::infinity();
  if (v.empty()) return std::nullopt;
  // strtod accepts "nan", "inf", hex floats and leading blanks; YAML numbers are plainer.
  for (char c : v)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' || c == '+' ||
          c == '-'))
      return std::nullopt;
  char* end = nullptr;
  double out = std::strtod(v.c_str(), &end);
  if (end != v.c_str() + v.size()) return std::nullopt;
  return out;
}

std::string format_double(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buf[64];
  // Shortest text that reads back to the same double (fixed or scientific, whichever is shorter).
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, ec == std::errc() ? end : buf);
  // Keep a decimal point so the value reads back as a number, not an integer.
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

[[noreturn]] void throw_at(const Origin& origin, std::string_view path, const std::string& what) {
  std::string msg = origin.str();
  if (!msg.empty()) msg += ": ";
  if (!path.empty()) {
    msg += path;
    msg += ": ";
  }
  msg += what;
  throw ConfigError(msg);
}

[[noreturn]] void throw_expected(const Node& n, std::string_view path, const std::string& expected) {
  throw_at(n.origin(), path, "expected " + expected + ", got " + describe_value(n));
}

std::filesystem::path resolve_path(const Node& n, const std::string& text) {
  std::filesystem::path p(text);
  if (p.is_absolute() || text.empty()) return p;
  // Relative to the file the value was written in; values from --set are relative to the cwd.
  const std::filesystem::path src(n.origin().source);
  std::error_code ec;
  if (n.origin().line > 0 && std::filesystem::is_regular_file(src, ec))
    return (src.parent_path() / p).lexically_normal();
  return std::filesystem::absolute(p, ec).lexically_normal();
}

// ---------------------------------------------------------------- Reader
Reader::Reader(const Node& node, std::string path) : node_(&node), path_(std::move(path)) {}

void Reader::finish() const {
  if (!node_->is_map()) return;
  for (const auto& [key, value] : node_->entries()) {
    if (std::find(visited_.begin(), visited_.end(), key) != visited_.end()) continue;
    std::string best;
    std::size_t best_d = std::string::npos;
    for (const auto& v : visited_) {
      std::size_t d = edit_distance(key, v);
      if (d < best_d) {
        best_d = d;
        best = v;
      }
    }
    std::string msg = "unknown key";
    if (!best.empty() && best_d <= std::max<std::size_t>(2, key.size() / 3))
      msg += "; did you mean '" + best + "'?";
    if (visited_.empty()) {
      msg += "; this section takes no keys";
    } else {
      msg += " (valid keys:";
      for (const auto& v : visited_) msg += " " + v;
      msg += ")";
    }
    throw_at(value.origin(), join_path(path_, key), msg);
  }
}

void Reader::missing(const FieldSpec& spec) const {
  std::string what = "missing required key '" + std::string(spec.key) + "'";
  if (!spec.doc.empty()) what += " (" + std::string(spec.doc) + ")";
  throw_at(node_->origin(), path_, what);
}

void Reader::check_range(const Node& n, double v, const FieldSpec& s, const std::string& path, bool integer) {
  if (!s.range.contains(v)) throw_expected(n, path, std::string(integer ? "an integer " : "a number ") + s.range.describe());
}

void Reader::read_scalar(const Node& n, std::string& out, const FieldSpec& s, const std::string& path) {
  if (!n.is_scalar()) throw_expected(n, path, s.path ? "a file path" : "a string");
  if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), n.value()) == s.choices.end()) {
    std::string list;
    for (const auto& c : s.choices) list += (list.empty() ? "" : ", ") + c;
    throw_expected(n, path, "one of: " + list);
  }
  out = n.value();
}

void Reader::read_plugin_ref(const Node& n, PluginRef& out, const std::string& path) {
  if (!n.is_map())
    throw_expected(n, path, "a plugin entry {plugin: <name>, <config keys>...}");
  const Node* name = n.find("plugin");
  if (name == nullptr) throw_at(n.origin(), path, "missing required key 'plugin' (the plugin's name)");
  if (!name->is_scalar() || name->value().empty())
    throw_expected(*name, join_path(path, "plugin"), "a plugin name such as apnav.reward.progress");
  out.plugin = name->value();
  out.enabled = true;
  out.origin = n.origin();
  if (const Node* en = n.find("enabled")) {
    auto v = parse_bool(*en);
    if (!v) throw_expected(*en, join_path(path, "enabled"), "true or false");
    out.enabled = *v;
  }
  out.config = Node::map(n.origin());
  for (const auto& [k, v] : n.entries())
    if (k != "plugin" && k != "enabled") out.config.set(k, v);
}

// ---------------------------------------------------------------- SchemaWriter
std::string SchemaWriter::flow(const Node& n) { return to_yaml_flow(n); }

std::string SchemaWriter::choices_text(const std::vector<std::string>& c) {
  std::string s = "one of:";
  for (const auto& x : c) s += " " + x;
  return s;
}

namespace {
nlohmann::json field_json(const FieldInfo& f) {
  nlohmann::json j{{"key", f.key},         {"type", f.type}, {"default", f.default_yaml},
                   {"doc", f.doc},         {"constraint", f.constraint},
                   {"required", f.required}};
  if (!f.fields.empty()) {
    auto& arr = j["fields"] = nlohmann::json::array();
    for (const auto& sub : f.fields) arr.push_back(field_json(sub));
  }
  return j;
}
FieldInfo field_from(const nlohmann::json& j) {
  FieldInfo f;
  f.key = j.at("key").get<std::string>();
  f.type = j.value("type", "");
  f.default_yaml = j.value("default", "");
  f.doc = j.value("doc", "");
  f.constraint = j.value("constraint", "");
  f.required = j.value("required", false);
  if (j.contains("fields"))
    for (const auto& sub : j.at("fields")) f.fields.push_back(field_from(sub));
  return f;
}
}  // namespace

std::string schema_to_json(const std::vector<FieldInfo>& fields) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& f : fields) arr.push_back(field_json(f));
  return arr.dump();
}

std::vector<FieldInfo> schema_from_json(std::string_view json) {
  std::vector<FieldInfo> out;
  try {
    auto arr = nlohmann::json::parse(json);
    for (const auto& j : arr) out.push_back(field_from(j));
  } catch (const nlohmann::json::exception& e) {
    throw PluginError(std::string("malformed config schema in plugin descriptor: ") + e.what());
  }
  return out;
}

}  // namespace apnav::config
