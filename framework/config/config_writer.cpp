#include "framework/config/config_writer.h"

#include <yaml-cpp/yaml.h>

#include <map>

namespace egom2p {

struct ConfigWriter::Impl {
  YAML::Emitter out;
};

namespace {

std::string real_text(double v) {
  std::string s = fmt::format("{}", v);
  // Keep it a YAML float (and our reader's number) even when integral: 1 -> 1.0.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

template <class T>
FieldCheck<T> no_check(const T& value) {
  return FieldCheck<T>(&value, nullptr, "", {}, true);
}

void comment(YAML::Emitter& out, std::string_view doc) {
  if (!doc.empty()) out << YAML::Comment(std::string(doc));
}

}  // namespace

ConfigWriter::ConfigWriter() : impl_(std::make_unique<Impl>()) { impl_->out << YAML::BeginMap; }
ConfigWriter::~ConfigWriter() = default;

FieldCheck<int64_t> ConfigWriter::key(std::string_view name, int64_t& value, std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << value;
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<double> ConfigWriter::key(std::string_view name, double& value, std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << real_text(value);
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<bool> ConfigWriter::key(std::string_view name, bool& value, std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << (value ? "true" : "false");
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<std::string> ConfigWriter::key(std::string_view name, std::string& value, std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << YAML::DoubleQuoted << value;
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<std::vector<int64_t>> ConfigWriter::key(std::string_view name, std::vector<int64_t>& value,
                                                   std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << YAML::Flow << value;
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<std::vector<double>> ConfigWriter::key(std::string_view name, std::vector<double>& value,
                                                  std::string_view doc) {
  std::vector<std::string> texts;
  for (double v : value) texts.push_back(real_text(v));
  impl_->out << YAML::Key << std::string(name) << YAML::Value << YAML::Flow << texts;
  comment(impl_->out, doc);
  return no_check(value);
}
FieldCheck<std::vector<std::string>> ConfigWriter::key(std::string_view name, std::vector<std::string>& value,
                                                       std::string_view doc) {
  impl_->out << YAML::Key << std::string(name) << YAML::Value << YAML::Flow << value;
  comment(impl_->out, doc);
  return no_check(value);
}

void ConfigWriter::fail(std::string_view key, const std::string& message) const {
  throw ConfigError({"<resolved config>", 0, 0}, std::string(key), message);
}

bool ConfigWriter::enter(std::string_view name, std::string_view doc) {
  impl_->out << YAML::Key << std::string(name);
  comment(impl_->out, doc);
  impl_->out << YAML::Value << YAML::BeginMap;
  return true;
}

void ConfigWriter::leave() { impl_->out << YAML::EndMap; }

namespace {

// path -> the value's YAML text (scalars, and flow sequences as their elements joined).
void flatten(const YAML::Node& node, const std::string& path, std::map<std::string, std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node)
      flatten(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(), out);
  } else if (node.IsSequence()) {
    std::string text = "[";
    for (size_t i = 0; i < node.size(); ++i) text += (i ? ", " : "") + YAML::Dump(node[i]);
    out[path] = text + "]";
  } else {
    out[path] = node.IsNull() ? "~" : node.Scalar();
  }
}

}  // namespace

std::string ConfigWriter::changed_keys(const std::string& yaml, const std::string& reference_yaml) {
  std::map<std::string, std::string> now, reference;
  flatten(YAML::Load(yaml), "", now);
  flatten(YAML::Load(reference_yaml), "", reference);
  std::string out;
  for (const auto& [path, value] : now) {
    const auto it = reference.find(path);
    if (it == reference.end() || it->second != value) out += path + ": " + value + "\n";
  }
  for (const auto& [path, value] : reference)
    if (!now.count(path)) out += path + ": (absent)\n";
  return out;
}

std::string ConfigWriter::finish() {
  impl_->out << YAML::EndMap;
  return std::string(impl_->out.c_str()) + "\n";
}

}  // namespace egom2p
