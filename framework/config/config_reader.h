#pragma once
// Fills config structs from a ConfigNode tree with strict validation: unknown keys (with a
// did-you-mean), wrong types and out-of-range values are ConfigErrors at the value's position.

#include "framework/config/config_node.h"
#include "framework/config/config_visitor.h"

namespace egom2p {

class ConfigReader final : public ConfigVisitor {
 public:
  explicit ConfigReader(const ConfigNode& root);

  /// Reads `s` from the whole document and rejects keys that `s` does not declare.
  template <class S>
  static void read(const ConfigNode& root, S& s) {
    ConfigReader reader(root);
    s.visit(reader);
    reader.finish();
  }

  FieldCheck<int64_t> key(std::string_view name, int64_t& value, std::string_view doc) override;
  FieldCheck<double> key(std::string_view name, double& value, std::string_view doc) override;
  FieldCheck<bool> key(std::string_view name, bool& value, std::string_view doc) override;
  FieldCheck<std::string> key(std::string_view name, std::string& value, std::string_view doc) override;
  FieldCheck<std::vector<int64_t>> key(std::string_view name, std::vector<int64_t>& value,
                                       std::string_view doc) override;
  FieldCheck<std::vector<double>> key(std::string_view name, std::vector<double>& value, std::string_view doc) override;
  FieldCheck<std::vector<std::string>> key(std::string_view name, std::vector<std::string>& value,
                                           std::string_view doc) override;

  bool reading() const override { return true; }
  [[noreturn]] void fail(std::string_view key, const std::string& message) const override;
  std::vector<std::string> present_keys() const override;
  bool enter(std::string_view name, std::string_view doc) override;
  void leave() override;
  /// Checks the root section for unknown keys; call after the root visit.
  void finish();

 private:
  struct Frame {
    const ConfigNode* node;  // null when the section is absent from the document
    std::string path;
    SourceLocation where;
    std::vector<std::string> declared;
  };

  template <class T, class Parse>
  FieldCheck<T> declare(std::string_view name, T& value, Parse parse);
  std::string full_key(std::string_view name) const;
  void check_unknown(const Frame& frame) const;

  std::vector<Frame> frames_;
};

}  // namespace egom2p
