#pragma once
// Dumps config structs as YAML with each key's doc as a comment: the "fully resolved" config
// that `egom2p config check` prints and every run saves beside its outputs.

#include "framework/config/config_visitor.h"

#include <memory>

namespace egom2p {

class ConfigWriter final : public ConfigVisitor {
 public:
  ConfigWriter();
  ~ConfigWriter() override;

  template <class S>
  static std::string write(S& s) {
    ConfigWriter writer;
    s.visit(writer);
    return writer.finish();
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

  bool reading() const override { return false; }
  [[noreturn]] void fail(std::string_view key, const std::string& message) const override;
  std::vector<std::string> present_keys() const override { return {}; }
  bool enter(std::string_view name, std::string_view doc) override;
  void leave() override;

  /// Closes the root map and returns the YAML text.
  std::string finish();

  /// The keys whose values differ between two dumps of the same struct, one `a.b.c: value`
  /// line each, sorted; comments (the docs) play no part. An identity hashed from it survives
  /// a new key added at the default that keeps the old behaviour, and an edited doc.
  static std::string changed_keys(const std::string& yaml, const std::string& reference_yaml);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace egom2p
