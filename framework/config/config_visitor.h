#pragma once
// Config sections are plain structs that declare each key once in `visit(ConfigVisitor&)`;
// that one declaration drives parsing, validation, `--set`, and the dump (STYLE 2, Config).
//
//   struct RuntimeConfig {
//     int64_t threads = 0;  // 0 = all cores
//     void visit(ConfigVisitor& v) { v.key("threads", threads, "intra-op threads").at_least(0); }
//   };

#include "framework/runtime/error.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace egom2p {

class ConfigVisitor;

/// The result of declaring a key: chained range checks that raise a ConfigError at the
/// value's position when the visitor is reading (they do nothing when it is writing).
template <class T>
class FieldCheck {
 public:
  /// `where` is the value's position when `present`, else that of the enclosing section.
  FieldCheck(const T* value, const ConfigVisitor* reader, std::string key, SourceLocation where, bool present)
      : value_(value), reader_(reader), key_(std::move(key)), where_(std::move(where)), present_(present) {}

  FieldCheck& at_least(double lo);
  FieldCheck& at_most(double hi);
  FieldCheck& positive();
  FieldCheck& in_range(double lo, double hi) { return at_least(lo).at_most(hi); }
  FieldCheck& one_of(const std::vector<std::string>& allowed);
  FieldCheck& non_empty();
  /// Fails when the key was not written in the config (no default makes sense).
  FieldCheck& required();

 private:
  [[noreturn]] void fail(const std::string& message) const;
  template <class F>
  void each(F f) const;

  const T* value_;
  const ConfigVisitor* reader_;  // null: not validating
  std::string key_;
  SourceLocation where_;
  bool present_;  // the key was written in the config (else the default is checked)
};

/// Walks config structs. Reading fills them from a ConfigNode tree; writing dumps them.
class ConfigVisitor {
 public:
  virtual ~ConfigVisitor() = default;

  virtual FieldCheck<int64_t> key(std::string_view name, int64_t& value, std::string_view doc) = 0;
  virtual FieldCheck<double> key(std::string_view name, double& value, std::string_view doc) = 0;
  virtual FieldCheck<bool> key(std::string_view name, bool& value, std::string_view doc) = 0;
  virtual FieldCheck<std::string> key(std::string_view name, std::string& value, std::string_view doc) = 0;
  virtual FieldCheck<std::vector<int64_t>> key(std::string_view name, std::vector<int64_t>& value,
                                               std::string_view doc) = 0;
  virtual FieldCheck<std::vector<double>> key(std::string_view name, std::vector<double>& value,
                                              std::string_view doc) = 0;
  virtual FieldCheck<std::vector<std::string>> key(std::string_view name, std::vector<std::string>& value,
                                                   std::string_view doc) = 0;

  /// A nested section: `s.visit(*this)` runs inside it.
  template <class S>
  void section(std::string_view name, S& s, std::string_view doc = {}) {
    if (enter(name, doc)) {
      s.visit(*this);
      leave();
    }
  }

  /// Whether this visitor fills structs from a document (checks are active).
  virtual bool reading() const = 0;
  /// Raises a ConfigError at the current section (cross-key checks in visit()).
  [[noreturn]] virtual void fail(std::string_view key, const std::string& message) const = 0;
  /// Keys the document has in the current section (reading only), e.g. to know which optional
  /// sections were written.
  virtual std::vector<std::string> present_keys() const = 0;

  virtual bool enter(std::string_view name, std::string_view doc) = 0;
  virtual void leave() = 0;
};

}  // namespace egom2p
