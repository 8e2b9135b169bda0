#pragma once
// The config document as a tree that remembers where every value came from, so errors can
// name file:line:col even after layering (`base:`) and `--set` overrides (design.md §3).

#include "framework/runtime/error.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace egom2p {

struct ConfigNode {
  enum class Type { kNull, kScalar, kSequence, kMap };

  Type type = Type::kNull;
  std::string scalar;                                   // kScalar: the text as written
  std::vector<ConfigNode> items;                        // kSequence
  std::vector<std::pair<std::string, ConfigNode>> map;  // kMap, in document order
  SourceLocation where;                                 // of the value
  SourceLocation key_where;                             // of its key, when it is a map value

  bool is_map() const { return type == Type::kMap; }
  const ConfigNode* find(const std::string& key) const;
  ConfigNode* find(const std::string& key);
  /// "a map", "a list", "a scalar", "null": for type errors.
  std::string describe() const;
};

/// Parses YAML text; `file` is only used for locations and messages.
ConfigNode parse_config_text(const std::string& text, const std::string& file);

/// Loads a file and the chain of files it layers on: a top-level `base: other.yaml` (or a list,
/// applied in order) is loaded first, relative to the file, and this file's keys override it;
/// maps merge key by key, scalars and lists replace. Cycles and missing files are ConfigErrors.
ConfigNode load_config_file(const std::string& path);

/// Applies "a.b.c=value" (value parsed as YAML, so lists work) on top of the tree.
void apply_config_override(ConfigNode& root, const std::string& assignment);

/// Deep merge of `over` into `base` (maps key by key, anything else replaces).
void merge_config(ConfigNode& base, const ConfigNode& over);

}  // namespace egom2p
