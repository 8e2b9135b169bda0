#include "framework/config/config_node.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace egom2p {
namespace fs = std::filesystem;

namespace {

SourceLocation location_of(const YAML::Mark& mark, const std::string& file) {
  // yaml-cpp marks are 0-based; -1 when unknown.
  if (mark.line < 0) return {file, 0, 0};
  return {file, mark.line + 1, mark.column + 1};
}

ConfigNode convert(const YAML::Node& node, const std::string& file) {
  ConfigNode out;
  out.where = location_of(node.Mark(), file);
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      out.type = ConfigNode::Type::kNull;
      break;
    case YAML::NodeType::Scalar:
      out.type = ConfigNode::Type::kScalar;
      out.scalar = node.Scalar();
      break;
    case YAML::NodeType::Sequence:
      out.type = ConfigNode::Type::kSequence;
      for (const auto& item : node) out.items.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      out.type = ConfigNode::Type::kMap;
      for (const auto& kv : node) {
        const SourceLocation key_where = location_of(kv.first.Mark(), file);
        if (!kv.first.IsScalar()) throw ConfigError(key_where, "", "map keys must be plain names");
        const std::string key = kv.first.Scalar();
        if (out.find(key)) throw ConfigError(key_where, key, "duplicate key");
        ConfigNode value = convert(kv.second, file);
        // A null value has no useful mark of its own; point at its key.
        if (value.type == ConfigNode::Type::kNull) value.where = key_where;
        value.key_where = key_where;
        out.map.emplace_back(key, std::move(value));
      }
      break;
  }
  return out;
}

std::string read_text(const std::string& path, const SourceLocation& referenced_from, const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  const bool folder = fs::is_directory(path);  // a folder opens, and reads as an empty config
  if (!in || folder) {
    const std::string what = folder             ? "'" + path + "' is a folder, not a config file"
                             : fs::exists(path) ? "cannot read config file '" + path + "'"
                                                : "config file '" + path + "' does not exist";
    if (referenced_from.file.empty()) throw ConfigError({path, 0, 0}, key, what);
    throw ConfigError(referenced_from, key, what);
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ConfigNode load_layered(const std::string& path, std::vector<std::string>& chain,
                        const SourceLocation& referenced_from) {
  const std::string text = read_text(path, referenced_from, referenced_from.file.empty() ? "" : "base");
  std::error_code ec;  // pipes such as /dev/fd/63 have no canonical path
  fs::path canonical_path = fs::weakly_canonical(path, ec);
  if (ec) canonical_path = fs::absolute(path, ec);
  const std::string canonical = canonical_path.string();
  for (const auto& c : chain) {
    if (c == canonical) {
      std::string cycle;
      for (const auto& p : chain) cycle += p + " -> ";
      throw ConfigError(referenced_from, "base", "include cycle: " + cycle + canonical);
    }
  }
  chain.push_back(canonical);

  ConfigNode doc = parse_config_text(text, path);
  if (doc.type == ConfigNode::Type::kNull) doc.type = ConfigNode::Type::kMap;  // empty file
  if (!doc.is_map()) throw ConfigError(doc.where, "", "a config file must be a map of keys, got " + doc.describe());

  ConfigNode merged;
  merged.type = ConfigNode::Type::kMap;
  merged.where = doc.where;
  if (const ConfigNode* base = doc.find("base")) {
    std::vector<const ConfigNode*> bases;
    if (base->type == ConfigNode::Type::kScalar) {
      bases.push_back(base);
    } else if (base->type == ConfigNode::Type::kSequence) {
      for (const auto& item : base->items) bases.push_back(&item);
    } else {
      throw ConfigError(base->where, "base", "expected a file name or a list of them, got " + base->describe());
    }
    for (const ConfigNode* b : bases) {
      if (b->type != ConfigNode::Type::kScalar)
        throw ConfigError(b->where, "base", "expected a file name, got " + b->describe());
      const fs::path target = fs::path(path).parent_path() / b->scalar;
      merge_config(merged, load_layered(target.lexically_normal().string(), chain, b->where));
    }
    auto& m = doc.map;
    m.erase(std::remove_if(m.begin(), m.end(), [](const auto& kv) { return kv.first == "base"; }), m.end());
  }
  merge_config(merged, doc);
  chain.pop_back();
  return merged;
}

}  // namespace

const ConfigNode* ConfigNode::find(const std::string& key) const {
  for (const auto& kv : map)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

ConfigNode* ConfigNode::find(const std::string& key) {
  for (auto& kv : map)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

std::string ConfigNode::describe() const {
  switch (type) {
    case Type::kNull:
      return "nothing (null)";
    case Type::kScalar:
      return "'" + scalar + "'";
    case Type::kSequence:
      return "a list";
    case Type::kMap:
      return "a map";
  }
  return "?";
}

ConfigNode parse_config_text(const std::string& text, const std::string& file) {
  try {
    return convert(YAML::Load(text), file);
  } catch (const YAML::Exception& e) {
    throw ConfigError(location_of(e.mark, file), "", "invalid YAML: " + e.msg);
  }
}

ConfigNode load_config_file(const std::string& path) {
  std::vector<std::string> chain;
  return load_layered(path, chain, SourceLocation{});
}

void merge_config(ConfigNode& base, const ConfigNode& over) {
  if (!base.is_map() || !over.is_map()) {
    base = over;
    return;
  }
  for (const auto& [key, value] : over.map) {
    if (ConfigNode* existing = base.find(key)) {
      merge_config(*existing, value);
      existing->key_where = value.key_where;
    } else {
      base.map.emplace_back(key, value);
    }
  }
}

void apply_config_override(ConfigNode& root, const std::string& assignment) {
  const SourceLocation where{"--set " + assignment, 0, 0};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) throw ConfigError(where, assignment, "expected key=value (e.g. runtime.threads=4)");
  const std::string path = assignment.substr(0, eq);
  std::vector<std::string> parts;
  std::string part;
  std::istringstream ss(path);
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (path.empty() || path.back() == '.' ||
      std::any_of(parts.begin(), parts.end(), [](const auto& p) { return p.empty(); }))
    throw ConfigError(where, path, "empty key segment; expected dotted names like train.batch_size");

  ConfigNode value = parse_config_text(assignment.substr(eq + 1), where.file);
  auto relocate = [&](auto& self, ConfigNode& n) -> void {
    n.where = where;
    n.key_where = where;
    for (auto& item : n.items) self(self, item);
    for (auto& kv : n.map) self(self, kv.second);
  };
  relocate(relocate, value);

  if (root.type == ConfigNode::Type::kNull) root.type = ConfigNode::Type::kMap;
  ConfigNode* node = &root;
  std::string walked;
  for (size_t i = 0; i < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    if (!node->is_map()) throw ConfigError(where, walked, "cannot set a key inside " + node->describe());
    ConfigNode* child = node->find(parts[i]);
    if (!child) {
      ConfigNode fresh;
      fresh.type = ConfigNode::Type::kMap;
      fresh.where = where;
      fresh.key_where = where;
      node->map.emplace_back(parts[i], fresh);
      child = &node->map.back().second;
    }
    if (i + 1 == parts.size()) {
      merge_config(*child, value);
      if (!value.is_map()) *child = value;
    } else if (child->type != ConfigNode::Type::kMap) {
      throw ConfigError(where, walked,
                        "is " + child->describe() + " (set at " + child->where.to_string() + "), not a section");
    }
    node = child;
  }
}

}  // namespace egom2p
