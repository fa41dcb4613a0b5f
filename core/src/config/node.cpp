#include "apnav/config/node.hpp"

#include <algorithm>

namespace apnav::config {

std::string Origin::str() const {
  if (line <= 0) return source;
  if (column <= 0) return source + ":" + std::to_string(line);
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

Node Node::null(Origin origin) {
  Node n;
  n.origin_ = std::move(origin);
  return n;
}
Node Node::scalar(std::string value, Origin origin, bool quoted) {
  Node n;
  n.type_ = Type::kScalar;
  n.value_ = std::move(value);
  n.quoted_ = quoted;
  n.origin_ = std::move(origin);
  return n;
}
Node Node::sequence(Origin origin) {
  Node n;
  n.type_ = Type::kSequence;
  n.origin_ = std::move(origin);
  return n;
}
Node Node::map(Origin origin) {
  Node n;
  n.type_ = Type::kMap;
  n.origin_ = std::move(origin);
  return n;
}

void Node::set_origin_recursive(const Origin& origin) {
  origin_ = origin;
  for (auto& i : items_) i.set_origin_recursive(origin);
  for (auto& e : entries_) e.second.set_origin_recursive(origin);
}

void Node::push_back(Node item) {
  if (type_ == Type::kNull) type_ = Type::kSequence;
  items_.push_back(std::move(item));
}

const Node* Node::find(std::string_view key) const {
  for (const auto& [k, v] : entries_)
    if (k == key) return &v;
  return nullptr;
}
Node* Node::find(std::string_view key) {
  for (auto& [k, v] : entries_)
    if (k == key) return &v;
  return nullptr;
}
Node* find_path(Node& root, std::string_view dotted) {
  Node* n = &root;
  while (n != nullptr && !dotted.empty()) {
    const auto dot = dotted.find('.');
    n = n->is_map() ? n->find(dotted.substr(0, dot)) : nullptr;
    dotted = dot == std::string_view::npos ? std::string_view{} : dotted.substr(dot + 1);
  }
  return n;
}
const Node* find_path(const Node& root, std::string_view dotted) { return find_path(const_cast<Node&>(root), dotted); }

Node& Node::set(std::string key, Node value) {
  if (type_ == Type::kNull) type_ = Type::kMap;
  if (Node* existing = find(key)) {
    *existing = std::move(value);
    return *existing;
  }
  entries_.emplace_back(std::move(key), std::move(value));
  return entries_.back().second;
}
bool Node::erase(std::string_view key) {
  auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.first == key; });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

std::string_view Node::type_name() const {
  switch (type_) {
    case Type::kNull: return "null";
    case Type::kScalar: return "a scalar";
    case Type::kSequence: return "a list";
    case Type::kMap: return "a map";
  }
  return "?";
}

bool operator==(const Node& a, const Node& b) {
  if (a.type_ != b.type_) return false;
  switch (a.type_) {
    case Node::Type::kNull: return true;
    case Node::Type::kScalar: return a.value_ == b.value_;
    case Node::Type::kSequence: return a.items_ == b.items_;
    case Node::Type::kMap:
      if (a.entries_.size() != b.entries_.size()) return false;
      for (const auto& [k, v] : a.entries_) {
        const Node* o = b.find(k);
        if (o == nullptr || !(*o == v)) return false;
      }
      return true;
  }
  return false;
}

namespace {
// An overlay entry that names another plugin replaces the entry instead of merging into it: the old
// plugin's settings mean nothing to the new one.
bool switches_plugin(const Node& base, const Node& overlay) {
  const Node* a = base.find("plugin");
  const Node* b = overlay.find("plugin");
  return a != nullptr && b != nullptr && a->is_scalar() && b->is_scalar() && a->value() != b->value();
}
}  // namespace

void merge_into(Node& base, const Node& overlay) {
  if (!base.is_map() || !overlay.is_map() || switches_plugin(base, overlay)) {
    base = overlay;
    return;
  }
  for (const auto& [key, value] : overlay.entries()) {
    if (value.is_null()) {
      base.erase(key);
    } else if (Node* existing = base.find(key)) {
      merge_into(*existing, value);
    } else {
      base.set(key, value);
    }
  }
}

std::string join_path(std::string_view parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  std::string out(parent);
  out += '.';
  out += key;
  return out;
}

}  // namespace apnav::config
