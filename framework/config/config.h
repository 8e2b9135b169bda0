#pragma once
// The run config (design.md §3): the keys every config shares, one section per registered
// modality (`modalities.<name>`), and the top-level sections that commands and plugins
// register ("train", "synth", ...). Loaded from YAML with layering and `--set` overrides.

#include "framework/config/config_visitor.h"
#include "framework/modality/modality.h"
#include "framework/plugins/registry.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace egom2p {

/// `runtime:` — how the process uses the machine (design.md §12).
struct RuntimeConfig {
  int64_t threads = 0;         // intra-op threads; 0 = all cores / LOCAL_WORLD_SIZE
  std::string device = "cpu";  // torch device string: cpu, cuda, cuda:1
  bool tune_allocator = true;  // glibc malloc: no mmap for big blocks, no trimming
  void visit(ConfigVisitor& v);
};

/// A top-level section owned by a command or a plugin, registered by name.
class ConfigSection {
 public:
  static constexpr const char* kRegistryName = "config section";
  virtual ~ConfigSection() = default;
  virtual void visit(ConfigVisitor& v) = 0;
};

/// Adapts a plain struct with visit(ConfigVisitor&) to a registered ConfigSection.
template <class S>
class ConfigSectionOf final : public ConfigSection {
 public:
  void visit(ConfigVisitor& v) override { value.visit(v); }
  S value;
};

using ConfigSectionRegistry = Registry<ConfigSection>;
extern template class Registry<ConfigSection>;

class Config {
 public:
  Config();  // every registered modality and section, at their defaults
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  ~Config();

  int64_t seed = 0;                 // drives every RNG of a run
  std::string out = "runs/egom2p";  // output folder
  std::string profile = "tiny";     // size preset: tiny (CPU) or base (the paper)
  RuntimeConfig runtime;
  std::vector<std::string> plugins;  // shared objects loaded before the rest is read

  void visit(ConfigVisitor& v);

  Modality& modality(const std::string& name) const;
  const std::vector<std::unique_ptr<Modality>>& modalities() const { return modalities_; }

  /// The registered section `name` as its struct type S (as registered).
  template <class S>
  S& section(const std::string& name) const {
    auto* typed = dynamic_cast<ConfigSectionOf<S>*>(&section_base(name));
    assert_typed(typed != nullptr, name);
    return typed->value;
  }

  /// The fully resolved config as YAML (shared keys, modalities, sections the file wrote).
  std::string dump();

 private:
  ConfigSection& section_base(const std::string& name) const;
  static void assert_typed(bool ok, const std::string& name);

  std::vector<std::unique_ptr<Modality>> modalities_;
  std::map<std::string, std::unique_ptr<ConfigSection>> sections_;
  std::vector<std::string> written_sections_;  // top-level sections present in the document
};

/// Loads `file` (empty: defaults only) with its `base:` chain, applies `overrides`
/// ("a.b=value"), loads the `plugins:` it names (relative to the file), and reads it strictly.
Config load_config(const std::string& file, const std::vector<std::string>& overrides = {});

}  // namespace egom2p

/// Registers a top-level config section `name` read into struct `Struct`.
#define EGOM2P_REGISTER_CONFIG_SECTION(Struct, name, help)                                                    \
  static const ::egom2p::Registrar<::egom2p::ConfigSection> EGOM2P_REGISTRY_CONCAT(egom2p_section_registrar_, \
                                                                                   __LINE__)(name, help, [] { \
    return std::unique_ptr<::egom2p::ConfigSection>(std::make_unique<::egom2p::ConfigSectionOf<Struct>>());   \
  })
