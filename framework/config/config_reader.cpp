#include "framework/config/config_reader.h"

#include "framework/config/size_literal.h"
#include "framework/util/text_util.h"

#include <algorithm>
#include <cctype>

namespace egom2p {
namespace {

[[noreturn]] void type_error(const ConfigNode& n, const std::string& key, const char* expected) {
  throw ConfigError(n.where, key, fmt::format("expected {}, got {}", expected, n.describe()));
}

const ConfigNode& scalar(const ConfigNode& n, const std::string& key, const char* expected) {
  if (n.type != ConfigNode::Type::kScalar) type_error(n, key, expected);
  return n;
}

int64_t to_int(const ConfigNode& n, const std::string& key) {
  static const char* kExpected = "an integer (e.g. 8, 50M, 1.5B)";
  const auto v = parse_count(scalar(n, key, kExpected).scalar);
  if (!v) type_error(n, key, kExpected);
  return *v;
}

double to_real(const ConfigNode& n, const std::string& key) {
  static const char* kExpected = "a number (e.g. 0.5, 2.5e-5, 10B)";
  const auto v = parse_real(scalar(n, key, kExpected).scalar);
  if (!v) type_error(n, key, kExpected);
  return *v;
}

bool to_bool(const ConfigNode& n, const std::string& key) {
  static const char* kExpected = "true or false";
  std::string s = scalar(n, key, kExpected).scalar;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  type_error(n, key, kExpected);
}

std::string read_string(const ConfigNode& n, const std::string& key) { return scalar(n, key, "a string").scalar; }

template <class T, class F>
std::vector<T> to_list(const ConfigNode& n, const std::string& key, F item) {
  if (n.type != ConfigNode::Type::kSequence) type_error(n, key, "a list (e.g. [1, 2])");
  std::vector<T> out;
  for (size_t i = 0; i < n.items.size(); ++i) out.push_back(item(n.items[i], fmt::format("{}[{}]", key, i)));
  return out;
}

}  // namespace

ConfigReader::ConfigReader(const ConfigNode& root) {
  frames_.push_back({root.is_map() ? &root : nullptr, "", root.where, {}});
  if (!root.is_map() && root.type != ConfigNode::Type::kNull)
    throw ConfigError(root.where, "", "a config must be a map of keys, got " + root.describe());
}

std::string ConfigReader::full_key(std::string_view name) const {
  const std::string& p = frames_.back().path;
  return p.empty() ? std::string(name) : p + "." + std::string(name);
}

template <class T, class Parse>
FieldCheck<T> ConfigReader::declare(std::string_view name, T& value, Parse parse) {
  Frame& frame = frames_.back();
  frame.declared.emplace_back(name);
  const std::string key = full_key(name);
  const ConfigNode* child = frame.node ? frame.node->find(std::string(name)) : nullptr;
  if (child) value = parse(*child, key);
  return FieldCheck<T>(&value, this, key, child ? child->where : frame.where, child != nullptr);
}

FieldCheck<int64_t> ConfigReader::key(std::string_view name, int64_t& value, std::string_view) {
  return declare(name, value, to_int);
}
FieldCheck<double> ConfigReader::key(std::string_view name, double& value, std::string_view) {
  return declare(name, value, to_real);
}
FieldCheck<bool> ConfigReader::key(std::string_view name, bool& value, std::string_view) {
  return declare(name, value, to_bool);
}
FieldCheck<std::string> ConfigReader::key(std::string_view name, std::string& value, std::string_view) {
  return declare(name, value, read_string);
}
FieldCheck<std::vector<int64_t>> ConfigReader::key(std::string_view name, std::vector<int64_t>& value,
                                                   std::string_view) {
  return declare(name, value, [](const ConfigNode& n, const std::string& k) { return to_list<int64_t>(n, k, to_int); });
}
FieldCheck<std::vector<double>> ConfigReader::key(std::string_view name, std::vector<double>& value, std::string_view) {
  return declare(name, value, [](const ConfigNode& n, const std::string& k) { return to_list<double>(n, k, to_real); });
}
FieldCheck<std::vector<std::string>> ConfigReader::key(std::string_view name, std::vector<std::string>& value,
                                                       std::string_view) {
  return declare(name, value,
                 [](const ConfigNode& n, const std::string& k) { return to_list<std::string>(n, k, read_string); });
}

void ConfigReader::fail(std::string_view key, const std::string& message) const {
  const Frame& frame = frames_.back();
  const ConfigNode* child = frame.node ? frame.node->find(std::string(key)) : nullptr;
  throw ConfigError(child ? child->where : frame.where, full_key(key), message);
}

std::vector<std::string> ConfigReader::present_keys() const {
  std::vector<std::string> keys;
  if (const ConfigNode* n = frames_.back().node)
    for (const auto& kv : n->map) keys.push_back(kv.first);
  return keys;
}

bool ConfigReader::enter(std::string_view name, std::string_view) {
  Frame& frame = frames_.back();
  frame.declared.emplace_back(name);
  const std::string key = full_key(name);
  const ConfigNode* child = frame.node ? frame.node->find(std::string(name)) : nullptr;
  if (child && !child->is_map() && child->type != ConfigNode::Type::kNull)
    type_error(*child, key, "a section (a map of keys)");
  const bool is_map = child && child->is_map();
  frames_.push_back({is_map ? child : nullptr, key, child ? child->where : frame.where, {}});
  return true;
}

void ConfigReader::check_unknown(const Frame& frame) const {
  if (!frame.node) return;
  for (const auto& [key, value] : frame.node->map) {
    if (std::find(frame.declared.begin(), frame.declared.end(), key) != frame.declared.end()) continue;
    const std::string full = frame.path.empty() ? key : frame.path + "." + key;
    std::string hint = did_you_mean(key, frame.declared);
    if (hint.empty()) {
      std::vector<std::string> sorted = frame.declared;
      std::sort(sorted.begin(), sorted.end());
      hint = "; known keys" + (frame.path.empty() ? std::string() : " of " + frame.path) + ": " + join(sorted, ", ");
    }
    throw ConfigError(value.key_where, full, "unknown key" + hint);
  }
}

void ConfigReader::leave() {
  check_unknown(frames_.back());
  frames_.pop_back();
}

void ConfigReader::finish() { check_unknown(frames_.front()); }

}  // namespace egom2p
