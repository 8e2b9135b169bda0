#include "framework/config/config.h"

#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"
#include "framework/config/config_writer.h"
#include "framework/plugins/plugin_loader.h"

#include <c10/core/Device.h>
#include <c10/util/Exception.h>

#include <algorithm>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;

template class Registry<ConfigSection>;

void RuntimeConfig::visit(ConfigVisitor& v) {
  v.key("threads", threads, "intra-op threads; 0 = all cores (divided by LOCAL_WORLD_SIZE, the ranks on this machine)")
      .at_least(0);
  v.key("device", device, "torch device: cpu, cuda, cuda:N").non_empty();
  if (v.reading()) {
    try {
      c10::Device parsed(device);
      (void)parsed;
    } catch (const c10::Error&) {
      v.fail("device", fmt::format("'{}' is not a device; expected cpu, cuda or cuda:N", device));
    }
  }
  v.key("tune_allocator", tune_allocator, "glibc malloc keeps big blocks (4-6x faster training steps)");
}

Config::Config() {
  for (const auto* entry : ModalityRegistry::global().entries()) modalities_.push_back(entry->factory());
  for (const auto* entry : ConfigSectionRegistry::global().entries()) sections_.emplace(entry->name, entry->factory());
  for (auto& m : modalities_) m->set_profile(parse_profile(profile));
}

Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::~Config() = default;

void Config::visit(ConfigVisitor& v) {
  v.key("seed", seed, "drives every RNG of the run").at_least(0);
  v.key("out", out, "output folder").non_empty();
  v.key("profile", profile, "size preset: tiny (CPU) or base (the paper)").one_of(profile_names());
  v.section("runtime", runtime);
  v.key("plugins", plugins, "plugin shared objects, loaded before the rest is read");

  if (v.reading()) {
    // Profile defaults first, so the file's modality keys override them.
    for (auto& m : modalities_) m->set_profile(parse_profile(profile));
    written_sections_.clear();
    for (const auto& key : v.present_keys())
      if (sections_.count(key)) written_sections_.push_back(key);
  }
  if (v.enter("modalities", "one section per registered modality")) {
    for (auto& m : modalities_) v.section(m->name(), *m);
    v.leave();
  }
  for (auto& [name, section] : sections_) {
    const bool written = std::find(written_sections_.begin(), written_sections_.end(), name) != written_sections_.end();
    if (v.reading() || written) v.section(name, *section);
  }
}

Modality& Config::modality(const std::string& name) const {
  for (const auto& m : modalities_)
    if (m->name() == name) return *m;
  ModalityRegistry::global().at(name);  // throws the "unknown modality ...; registered" error
  throw UsageError("modality '" + name + "' was registered after this config was created");
}

ConfigSection& Config::section_base(const std::string& name) const {
  const auto it = sections_.find(name);
  if (it == sections_.end()) {
    ConfigSectionRegistry::global().at(name);
    throw UsageError("config section '" + name + "' was registered after this config was created");
  }
  return *it->second;
}

void Config::assert_typed(bool ok, const std::string& name) {
  TORCH_INTERNAL_ASSERT(ok, "config section '", name, "' requested with the wrong struct type");
}

std::string Config::dump() { return ConfigWriter::write(*this); }

namespace {

// `plugins:` must be loaded before the document is read: they may register modalities and
// sections that the rest of the document uses.
struct PluginList {
  std::vector<std::string> plugins;
  void visit(ConfigVisitor& v) { v.key("plugins", plugins, ""); }
};

}  // namespace

Config load_config(const std::string& file, const std::vector<std::string>& overrides) {
  ConfigNode root;
  root.type = ConfigNode::Type::kMap;
  if (!file.empty()) root = load_config_file(file);
  for (const auto& o : overrides) apply_config_override(root, o);

  PluginList list;
  ConfigReader pre(root);
  list.visit(pre);  // no finish(): the other keys are read below
  const fs::path dir = file.empty() ? fs::current_path() : fs::path(file).parent_path();
  for (const auto& p : list.plugins) {
    const fs::path path = fs::path(p).is_absolute() ? fs::path(p) : dir / p;
    load_plugin(path.lexically_normal().string());
  }

  Config config;
  ConfigReader::read(root, config);
  return config;
}

}  // namespace egom2p
