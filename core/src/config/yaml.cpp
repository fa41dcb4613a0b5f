#include "apnav/config/yaml.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include <sstream>

#include "apnav/config/archive.hpp"
#include "apnav/error.hpp"
#include "apnav/files.hpp"

namespace apnav::config {
namespace {

Origin origin_of(const YAML::Mark& mark, const std::string& source) {
  if (mark.is_null()) return {source, 0, 0};
  return {source, mark.line + 1, mark.column + 1};
}

// A parse that only checks the syntax and counts documents.
struct IgnoreEvents final : YAML::EventHandler {
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Counts the nodes a document expands to: an alias is a reference in yaml-cpp's tree but a copy in
// ours, so a few lines of nested aliases ("billion laughs") would otherwise expand without bound.
struct Budget {
  const std::string& source;
  std::size_t nodes = 0;
  void take(const YAML::Node& y) {
    if (++nodes <= limits::kYamlNodes) return;
    throw ConfigError(fmt::format("{}: the YAML expands to more than {} nodes (aliases count at every use); "
                                  "apnav reads documents of at most that many",
                                  origin_of(y.Mark(), source).str(), limits::kYamlNodes));
  }
};

Node convert(const YAML::Node& y, const std::string& source, Budget& budget) {
  budget.take(y);
  Origin origin = origin_of(y.Mark(), source);
  switch (y.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return Node::null(origin);
    case YAML::NodeType::Scalar:
      // yaml-cpp tags plain scalars "?" and quoted ones "!".
      return Node::scalar(y.Scalar(), origin, y.Tag() == "!");
    case YAML::NodeType::Sequence: {
      Node n = Node::sequence(origin);
      for (const auto& item : y) n.push_back(convert(item, source, budget));
      return n;
    }
    case YAML::NodeType::Map: {
      Node n = Node::map(origin);
      for (const auto& kv : y) {
        if (!kv.first.IsScalar())
          throw ConfigError(origin_of(kv.first.Mark(), source).str() + ": map keys must be plain strings");
        const std::string key = kv.first.Scalar();
        if (n.find(key) != nullptr)
          throw ConfigError(origin_of(kv.first.Mark(), source).str() + ": duplicate key '" + key + "'");
        Node value = convert(kv.second, source, budget);
        // A null value has no useful mark of its own; point at its key instead.
        if (value.is_null()) value.set_origin(origin_of(kv.first.Mark(), source));
        n.set(key, std::move(value));
      }
      return n;
    }
  }
  return Node::null(origin);
}

// Would a plain (unquoted) scalar with this text be read back as something other than a string?
bool needs_quotes(const Node& n) {
  if (!n.quoted()) return false;
  const std::string& v = n.value();
  if (v.empty()) return true;
  Node plain = Node::scalar(v);
  if (parse_bool(plain) || parse_double(plain)) return true;
  if (v == "~" || v == "null" || v == "Null" || v == "NULL") return true;
  return false;
}

void emit(YAML::Emitter& out, const Node& n) {
  switch (n.type()) {
    case Node::Type::kNull: out << YAML::Null; break;
    case Node::Type::kScalar:
      if (needs_quotes(n)) out << YAML::DoubleQuoted << n.value();
      else out << n.value();
      break;
    case Node::Type::kSequence:
      out << YAML::BeginSeq;
      for (const auto& item : n.items()) emit(out, item);
      out << YAML::EndSeq;
      break;
    case Node::Type::kMap:
      out << YAML::BeginMap;
      for (const auto& [k, v] : n.entries()) {
        out << YAML::Key << k << YAML::Value;
        emit(out, v);
      }
      out << YAML::EndMap;
      break;
  }
}

// Lists of scalars read best on one line ([1, 2, 3]); everything else in block style.
void emit_pretty(YAML::Emitter& out, const Node& n) {
  if (n.is_sequence()) {
    bool all_scalar = true;
    for (const auto& item : n.items()) all_scalar = all_scalar && item.is_scalar();
    if (all_scalar) out << YAML::Flow;
  }
  if (n.is_map()) {
    out << YAML::BeginMap;
    for (const auto& [k, v] : n.entries()) {
      out << YAML::Key << k << YAML::Value;
      emit_pretty(out, v);
    }
    out << YAML::EndMap;
  } else if (n.is_sequence()) {
    out << YAML::BeginSeq;
    for (const auto& item : n.items()) emit_pretty(out, item);
    out << YAML::EndSeq;
  } else {
    emit(out, n);
  }
}

}  // namespace

Node parse_yaml(std::string_view text, const std::string& source) {
  Node root = parse_yaml_value(text, source);
  if (root.is_null()) return Node::map(Origin{source, 1, 1});
  return root;
}

Node parse_yaml_value(std::string_view text, const std::string& source) {
  try {
    // Not YAML::LoadAll: in yaml-cpp 0.7 it loops without end, allocating, on input such as ","
    // (jbeder/yaml-cpp#1040, fixed upstream by #1319). The documents are counted by a parse that
    // stops at the second, and the first is loaded on its own.
    std::string owned(text);
    {
      std::istringstream in(owned);
      YAML::Parser parser(in);
      IgnoreEvents ignore;
      int documents = 0;
      while (documents < 2 && parser.HandleNextDocument(ignore)) ++documents;
      if (documents == 0) return Node::null(Origin{source, 1, 1});
      if (documents > 1) throw ConfigError(source + ": expected one YAML document, found more");
    }
    Budget budget{source};
    return convert(YAML::Load(owned), source, budget);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's guard against stack exhaustion; its own message reads "bad file".
    throw ConfigError(fmt::format("{}: YAML nested {} levels deep; apnav reads documents nested less deep",
                                  origin_of(e.mark, source).str(), e.depth()));
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin_of(e.mark, source).str() + ": YAML syntax error: " + e.msg);
  }
}

Node load_yaml_file(const std::filesystem::path& path) {
  return parse_yaml(read_whole_file_or_throw<ConfigError>(path, limits::kScenarioFileBytes, "YAML file"),
                    path.string());
}

std::string to_yaml(const Node& node) {
  YAML::Emitter out;
  out.SetIndent(2);
  emit_pretty(out, node);
  std::string s = out.c_str();
  if (!s.empty() && s.back() != '\n') s += '\n';
  return s;
}

std::string to_yaml_flow(const Node& node) {
  YAML::Emitter out;
  out << YAML::Flow;
  emit(out, node);
  return out.c_str();
}

}  // namespace apnav::config
