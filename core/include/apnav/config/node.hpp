// A YAML-like configuration tree in which every node remembers where it was written (file, line,
// column). Scenario overlays and --set overrides are merged on this tree, so an error found much
// later, while a plugin parses its typed config, still names the file and line of the bad value.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace apnav::config {

/// Where a value came from: a file position, or a pseudo-source such as "--set a.b=1".
struct Origin {
  std::string source;  ///< file path or description of the source
  int line = 0;        ///< 1-based; 0 when not applicable
  int column = 0;      ///< 1-based; 0 when not applicable

  /// "file:line:col", "file:line" or "source".
  [[nodiscard]] std::string str() const;
};

class Node {
 public:
  enum class Type { kNull, kScalar, kSequence, kMap };
  using Entry = std::pair<std::string, Node>;

  Node() = default;
  static Node null(Origin origin = {});
  static Node scalar(std::string value, Origin origin = {}, bool quoted = false);
  static Node sequence(Origin origin = {});
  static Node map(Origin origin = {});

  [[nodiscard]] Type type() const { return type_; }
  [[nodiscard]] bool is_null() const { return type_ == Type::kNull; }
  [[nodiscard]] bool is_scalar() const { return type_ == Type::kScalar; }
  [[nodiscard]] bool is_sequence() const { return type_ == Type::kSequence; }
  [[nodiscard]] bool is_map() const { return type_ == Type::kMap; }
  [[nodiscard]] const Origin& origin() const { return origin_; }
  void set_origin(Origin origin) { origin_ = std::move(origin); }
  /// Sets the origin of this node and of everything below it.
  void set_origin_recursive(const Origin& origin);

  /// Scalar text. A quoted YAML scalar is always a string; a plain one may be a number or bool.
  [[nodiscard]] const std::string& value() const { return value_; }
  [[nodiscard]] bool quoted() const { return quoted_; }

  // Sequence access.
  [[nodiscard]] const std::vector<Node>& items() const { return items_; }
  void push_back(Node item);

  // Map access; entries keep their written order (overlays append new keys).
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const Node* find(std::string_view key) const;
  [[nodiscard]] Node* find(std::string_view key);
  /// Inserts or replaces `key`; returns the stored node.
  Node& set(std::string key, Node value);
  /// Removes `key` if present; returns whether it was.
  bool erase(std::string_view key);

  /// Human-readable kind for error messages ("a map", "a list", "a scalar", "null").
  [[nodiscard]] std::string_view type_name() const;

  /// Structural equality (ignores origins).
  friend bool operator==(const Node& a, const Node& b);

 private:
  Type type_ = Type::kNull;
  std::string value_;
  bool quoted_ = false;
  std::vector<Node> items_;
  std::vector<Entry> entries_;
  Origin origin_;
};

/// Deep merge: maps are merged key by key (recursively); any other overlay value replaces the base.
/// A null overlay value for a key removes that key ("key: ~" deletes an inherited entry).
/// An overlay map whose `plugin` differs from the base map's replaces it whole (a plugin's settings
/// do not carry over to another plugin).
void merge_into(Node& base, const Node& overlay);

/// The value at a dotted key path ("world.num_obstacles") under nested maps, or nullptr.
const Node* find_path(const Node& root, std::string_view dotted);
Node* find_path(Node& root, std::string_view dotted);

/// Joins a key path for messages: "rewards.progress.lambda_d".
std::string join_path(std::string_view parent, std::string_view key);

}  // namespace apnav::config
