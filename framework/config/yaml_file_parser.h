#pragma once
// Internal to framework/ (it includes yaml-cpp, a private dependency): reading a small YAML data
// file (a clip's meta.yaml, a token manifest) with positions, so every error names
// file:line:col and the dotted key.

#include "framework/runtime/error.h"
#include "framework/util/text_util.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <ios>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace egom2p {

class YamlFileParser {
 public:
  /// `root_name`: what the document is called in messages about its top level ("meta").
  YamlFileParser(std::string file, std::string root_name) : file_(std::move(file)), root_name_(std::move(root_name)) {}

  /// The parsed document, a mapping; DataError with the position on a syntax error, another
  /// kind of document or a missing file.
  YAML::Node load() const {
    // Before yaml-cpp, which throws from its reader on a folder and leaks that reader's buffer.
    if (std::filesystem::is_directory(file_)) throw DataError(file_ + ": cannot be read: a folder, not a file");
    try {
      YAML::Node root = YAML::LoadFile(file_);
      if (!root.IsMap()) fail(root, root_name_, "expected a mapping of keys");
      return root;
    } catch (const YAML::BadFile&) {
      throw DataError(file_ + ": cannot be read");
    } catch (const std::ios_base::failure& e) {  // a folder under the file's name, a read error
      throw DataError(fmt::format("{}: cannot be read: {}", file_, e.what()));
    } catch (const YAML::Exception& e) {
      throw DataError(fmt::format("{}:{}:{}: {}", file_, e.mark.line + 1, e.mark.column + 1, e.msg));
    }
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& msg) const {
    const YAML::Mark mark = node.Mark();
    const std::string pos = mark.line >= 0 ? fmt::format(":{}:{}", mark.line + 1, mark.column + 1) : "";
    throw DataError(fmt::format("{}{}: {}: {}", file_, pos, key, msg));
  }

  void check_keys(const YAML::Node& map, const std::string& prefix, const std::set<std::string>& known) const {
    if (!map.IsMap()) fail(map, prefix.empty() ? root_name_ : prefix, "expected a mapping");
    for (const auto& kv : map) {
      const std::string key = key_name(kv.first, prefix);
      if (known.count(key)) continue;
      const std::vector<std::string> names(known.begin(), known.end());
      fail(kv.first, prefix.empty() ? key : prefix + "." + key, "unknown key" + did_you_mean(key, names));
    }
  }

  /// A mapping's key as a name; DataError unless it is a plain scalar (`? [a, b]: c` is not).
  std::string key_name(const YAML::Node& key, const std::string& prefix) const {
    if (!key.IsScalar()) fail(key, prefix.empty() ? root_name_ : prefix, "a key must be a plain name");
    return key.Scalar();
  }

  template <typename T>
  T get(const YAML::Node& map, const std::string& name, const std::string& key) const {
    if (!map.IsMap()) fail(map, key, "expected a mapping around it");
    const YAML::Node node = map[name];
    if (!node) fail(map, key, "missing");
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      fail(node, key, fmt::format("'{}' is not {}", node.Scalar(), what<T>()));
    }
  }

 private:
  template <typename T>
  static const char* what() {
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    if constexpr (std::is_arithmetic_v<T>) return "a number";
    return "of the expected type";
  }

  std::string file_;
  std::string root_name_;
};

}  // namespace egom2p
