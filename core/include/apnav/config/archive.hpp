// Typed, strict plugin configs.
//
// A config is a plain struct with defaults in its members and one `describe` template that lists
// every field with its key, documentation and constraints:
//
//   struct ProgressConfig {
//     double lambda_d = 1.0;
//     std::string form = "paper";
//     template <class A> void describe(A& a) {
//       a("lambda_d", lambda_d, "weight of the distance progress, per metre", at_least(0.0));
//       a("form", form, "which equation to use", one_of({"paper", "reference"}));
//     }
//   };
//
// The same `describe` drives three archives: Reader (strict parse of a config::Node: unknown keys,
// wrong types, out-of-range values and missing required keys are ConfigErrors naming file, line and
// key path), Writer (the resolved values back into a Node, defaults included) and SchemaWriter (the
// schema that `apnav plugins` prints). An optional `std::string validate() const` member checks
// cross-field constraints after parsing; a non-empty return is reported as an error.
#pragma once

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "apnav/config/node.hpp"

namespace apnav::config {

// ---------------------------------------------------------------- field constraints
struct Range {
  std::optional<double> min, max;
  bool min_exclusive = false;
  bool max_exclusive = false;
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;  ///< ">= 0", "in [0, 1]", "> 0" ...
  [[nodiscard]] bool empty() const { return !min && !max; }
};
inline Range at_least(double v) { return {v, std::nullopt, false, false}; }
inline Range greater_than(double v) { return {v, std::nullopt, true, false}; }
inline Range at_most(double v) { return {std::nullopt, v, false, false}; }
inline Range between(double lo, double hi) { return {lo, hi, false, false}; }

struct OneOf {
  std::vector<std::string> choices;
};
inline OneOf one_of(std::vector<std::string> choices) { return {std::move(choices)}; }

/// The key must be present (no default is meaningful).
struct Required {};
inline constexpr Required required{};

/// A path field; relative values resolve against the directory of the file the value is written in.
struct FilePath {};
inline constexpr FilePath file_path{};

struct FieldSpec {
  std::string_view key;
  std::string_view doc;
  Range range;
  std::vector<std::string> choices;
  bool required = false;
  bool path = false;
};

namespace detail {
inline void apply(FieldSpec& s, const Range& r) { s.range = r; }
inline void apply(FieldSpec& s, const OneOf& o) { s.choices = o.choices; }
inline void apply(FieldSpec& s, Required) { s.required = true; }
inline void apply(FieldSpec& s, FilePath) { s.path = true; }
template <class... O>
FieldSpec make_spec(std::string_view key, std::string_view doc, O&&... opts) {
  FieldSpec s{key, doc, {}, {}, false, false};
  (apply(s, opts), ...);
  return s;
}
}  // namespace detail

// ---------------------------------------------------------------- plugin references
/// A scenario slot: `{plugin: apnav.reward.progress, enabled: true, <plugin config keys...>}`.
/// The keys `plugin` and `enabled` are reserved; the rest is the plugin's own config.
struct PluginRef {
  std::string plugin;
  bool enabled = true;
  Node config = Node::map();
  Origin origin;
};

/// An ordered map of named entries, read from a YAML map in written order.
template <class T>
using Named = std::vector<std::pair<std::string, T>>;

// ---------------------------------------------------------------- type traits
class Reader;
class Writer;
class SchemaWriter;

template <class T>
concept Describable = requires(T& t, Reader& r) { t.describe(r); };
template <class T>
concept Validatable = requires(const T& t) {
  { t.validate() } -> std::convertible_to<std::string>;
};
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_named : std::false_type {};
template <class T>
struct is_named<std::vector<std::pair<std::string, T>>> : std::true_type {};
template <class T>
struct is_array : std::false_type {};
template <class T, std::size_t N>
struct is_array<std::array<T, N>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

// Scalar parsing helpers (definitions in archive.cpp). Each returns nullopt when the text is not
// of that type.
std::optional<bool> parse_bool(const Node& n);
std::optional<std::int64_t> parse_int(const Node& n);
std::optional<double> parse_double(const Node& n);
std::string format_double(double v);

[[noreturn]] void throw_at(const Origin& origin, std::string_view path, const std::string& what);
[[noreturn]] void throw_expected(const Node& n, std::string_view path, const std::string& expected);
std::filesystem::path resolve_path(const Node& n, const std::string& text);

// ---------------------------------------------------------------- Reader
class Reader {
 public:
  /// `node` must be a map (or null, read as empty); `path` is the key path for messages.
  Reader(const Node& node, std::string path);

  template <class T, class... O>
  void operator()(std::string_view key, T& value, std::string_view doc, O&&... opts) {
    FieldSpec spec = detail::make_spec(key, doc, std::forward<O>(opts)...);
    visited_.emplace_back(key);
    const Node* child = node_->is_map() ? node_->find(key) : nullptr;
    if (child == nullptr) {
      if (spec.required) missing(spec);
      return;
    }
    read(*child, value, spec, join_path(path_, key));
  }

  /// Errors on keys that no field visited (with a "did you mean" suggestion).
  void finish() const;

  /// Parses `node` strictly into `value` (which must be Describable), including finish/validate.
  template <class T>
  static void parse(const Node& node, T& value, const std::string& path) {
    FieldSpec spec{};
    read(node, value, spec, path);
  }

 private:
  [[noreturn]] void missing(const FieldSpec& spec) const;
  static void check_range(const Node& n, double v, const FieldSpec& s, const std::string& path, bool integer = false);
  static void read_scalar(const Node& n, std::string& out, const FieldSpec& s, const std::string& path);
  static void read_plugin_ref(const Node& n, PluginRef& out, const std::string& path);

  template <class T>
  static void read(const Node& n, T& out, const FieldSpec& s, const std::string& path) {
    if constexpr (std::is_same_v<T, bool>) {
      auto v = parse_bool(n);
      if (!v) throw_expected(n, path, "true or false");
      out = *v;
    } else if constexpr (std::is_integral_v<T>) {
      auto v = parse_int(n);
      if (!v) throw_expected(n, path, "an integer" + suffix(s));
      bool fits = true;
      if constexpr (std::is_signed_v<T>) {
        fits = *v >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
               *v <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
      } else {
        fits = *v >= 0 && static_cast<std::uint64_t>(*v) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
      }
      if (!fits)
        throw_expected(n, path, std::is_signed_v<T> ? "an integer that fits the field" : "a non-negative integer");
      check_range(n, static_cast<double>(*v), s, path, true);
      out = static_cast<T>(*v);
    } else if constexpr (std::is_floating_point_v<T>) {
      auto v = parse_double(n);
      if (!v) throw_expected(n, path, "a number" + suffix(s));
      check_range(n, *v, s, path);
      out = static_cast<T>(*v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      read_scalar(n, out, s, path);
      if (s.path) out = resolve_path(n, out).string();
    } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
      std::string text;
      read_scalar(n, text, s, path);
      out = resolve_path(n, text);
    } else if constexpr (std::is_same_v<T, Node>) {
      out = n;
    } else if constexpr (std::is_same_v<T, PluginRef>) {
      read_plugin_ref(n, out, path);
    } else if constexpr (is_optional<T>::value) {
      if (n.is_null()) {
        out.reset();
      } else {
        typename T::value_type v{};
        read(n, v, s, path);
        out = std::move(v);
      }
    } else if constexpr (is_named<T>::value) {
      if (!n.is_map() && !n.is_null()) throw_expected(n, path, "a map of named entries");
      out.clear();
      for (const auto& [k, child] : n.entries()) {
        if (child.is_null()) continue;  // "name: ~" removes an inherited entry
        typename T::value_type::second_type v{};
        read(child, v, s, join_path(path, k));
        out.emplace_back(k, std::move(v));
      }
    } else if constexpr (is_vector<T>::value) {
      if (!n.is_sequence()) throw_expected(n, path, "a list");
      out.clear();
      for (std::size_t i = 0; i < n.items().size(); ++i) {
        typename T::value_type v{};
        read(n.items()[i], v, s, path + "[" + std::to_string(i) + "]");
        out.push_back(std::move(v));
      }
    } else if constexpr (is_array<T>::value) {
      if (!n.is_sequence() || n.items().size() != out.size())
        throw_expected(n, path, "a list of " + std::to_string(out.size()) + " values");
      for (std::size_t i = 0; i < out.size(); ++i)
        read(n.items()[i], out[i], s, path + "[" + std::to_string(i) + "]");
    } else if constexpr (Describable<T>) {
      if (!n.is_map() && !n.is_null()) throw_expected(n, path, "a map of settings");
      Reader sub(n, path);
      out.describe(sub);
      sub.finish();
      if constexpr (Validatable<T>) {
        std::string err = out.validate();
        if (!err.empty()) throw_at(n.origin(), path, err);
      }
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }
  static std::string suffix(const FieldSpec& s) {
    return s.range.empty() ? std::string() : " " + s.range.describe();
  }

  const Node* node_;
  std::string path_;
  std::vector<std::string> visited_;
};

// ---------------------------------------------------------------- Writer
/// Writes the current values of a Describable struct into a map Node.
class Writer {
 public:
  Writer() : node_(Node::map()) {}

  template <class T, class... O>
  void operator()(std::string_view key, const T& value, std::string_view /*doc*/, O&&... /*opts*/) {
    node_.set(std::string(key), write(value));
  }

  [[nodiscard]] const Node& node() const { return node_; }

  template <class T>
  static Node write(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      return Node::scalar(v ? "true" : "false");
    } else if constexpr (std::is_integral_v<T>) {
      return Node::scalar(std::to_string(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      return Node::scalar(format_double(static_cast<double>(v)));
    } else if constexpr (std::is_same_v<T, std::string>) {
      return Node::scalar(v, {}, true);
    } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
      return Node::scalar(v.string(), {}, true);
    } else if constexpr (std::is_same_v<T, Node>) {
      return v;
    } else if constexpr (std::is_same_v<T, PluginRef>) {
      Node n = Node::map();
      n.set("plugin", Node::scalar(v.plugin, {}, true));
      n.set("enabled", write(v.enabled));
      for (const auto& [k, c] : v.config.entries()) n.set(k, c);
      return n;
    } else if constexpr (is_optional<T>::value) {
      return v ? write(*v) : Node::null();
    } else if constexpr (is_named<T>::value) {
      Node n = Node::map();
      for (const auto& [k, c] : v) n.set(k, write(c));
      return n;
    } else if constexpr (is_vector<T>::value || is_array<T>::value) {
      Node n = Node::sequence();
      for (const auto& e : v) n.push_back(write(e));
      return n;
    } else if constexpr (Describable<T>) {
      Writer w;
      const_cast<T&>(v).describe(w);  // describe() is non-const by design; Writer only reads
      return w.node_;
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

 private:
  Node node_;
};

/// The resolved config of `value` as a Node (all fields, defaults included).
template <Describable T>
Node to_node(const T& value) {
  return Writer::write(value);
}

// ---------------------------------------------------------------- SchemaWriter
/// One field of a config schema, as `apnav plugins` prints it and the descriptor carries it.
struct FieldInfo {
  std::string key;
  std::string type;           ///< bool, int, number, string, path, list, map, plugin, ...
  std::string default_yaml;   ///< default value as one-line YAML
  std::string doc;
  std::string constraint;     ///< "in [0, 1]", "one of: a, b", "" ...
  bool required = false;
  std::vector<FieldInfo> fields;  ///< nested struct fields
};

class SchemaWriter {
 public:
  template <class T, class... O>
  void operator()(std::string_view key, const T& value, std::string_view doc, O&&... opts) {
    FieldSpec s = detail::make_spec(key, doc, std::forward<O>(opts)...);
    FieldInfo f;
    f.key = std::string(key);
    f.doc = std::string(doc);
    f.required = s.required;
    f.type = type_name<T>(s);
    f.default_yaml = s.required ? std::string() : flow(Writer::write(value));
    if (!s.range.empty()) f.constraint = s.range.describe();
    if (!s.choices.empty()) f.constraint = choices_text(s.choices);
    if constexpr (Describable<T>) {
      SchemaWriter sub;
      const_cast<T&>(value).describe(sub);
      f.fields = std::move(sub.fields_);
    }
    fields_.push_back(std::move(f));
  }

  [[nodiscard]] const std::vector<FieldInfo>& fields() const { return fields_; }

  template <Describable T>
  static std::vector<FieldInfo> of(const T& value) {
    SchemaWriter w;
    const_cast<T&>(value).describe(w);
    return std::move(w.fields_);
  }

 private:
  static std::string flow(const Node& n);
  static std::string choices_text(const std::vector<std::string>& c);
  template <class T>
  static std::string type_name(const FieldSpec& s) {
    if constexpr (std::is_same_v<T, bool>) return "bool";
    else if constexpr (std::is_integral_v<T>) return "int";
    else if constexpr (std::is_floating_point_v<T>) return "number";
    else if constexpr (std::is_same_v<T, std::string>) return s.path ? "path" : "string";
    else if constexpr (std::is_same_v<T, std::filesystem::path>) return "path";
    else if constexpr (std::is_same_v<T, PluginRef>) return "plugin";
    else if constexpr (is_optional<T>::value) return type_name<typename T::value_type>(s) + "?";
    else if constexpr (is_named<T>::value)
      return "map of " + type_name<typename T::value_type::second_type>(s);
    else if constexpr (is_vector<T>::value) return "list of " + type_name<typename T::value_type>(s);
    else if constexpr (is_array<T>::value)
      return "list of " + std::to_string(std::tuple_size_v<T>) + " " +
             type_name<typename T::value_type>(s);
    else if constexpr (Describable<T>) return "map";
    else return "value";
  }

  std::vector<FieldInfo> fields_;
};

/// Schema <-> JSON text (the form the plugin descriptor carries across the C ABI).
std::string schema_to_json(const std::vector<FieldInfo>& fields);
std::vector<FieldInfo> schema_from_json(std::string_view json);

/// Parses `node` (strict) into a default-constructed T.
template <Describable T>
T parse(const Node& node, const std::string& path) {
  T value{};
  Reader::parse(node, value, path);
  return value;
}

}  // namespace apnav::config
