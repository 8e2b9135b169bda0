#include "framework/plugins/plugin_loader.h"

#include "framework/config/config.h"
#include "framework/modality/dataset_adapter.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace egom2p {
namespace fs = std::filesystem;
namespace {

std::mutex g_mutex;
std::vector<std::string>& loaded() {
  static std::vector<std::string> paths;
  return paths;
}

}  // namespace

void load_plugin(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw UsageError(fmt::format("plugin '{}': no such file", path));
  const std::string canonical = fs::canonical(path).string();
  for (const auto& p : loaded())
    if (p == canonical) return;
  // RTLD_GLOBAL: a plugin may itself be a dependency of a later plugin.
  if (dlopen(canonical.c_str(), RTLD_NOW | RTLD_GLOBAL) == nullptr) {
    const char* why = dlerror();
    throw UsageError(fmt::format("plugin '{}': cannot load: {}", path, why ? why : "unknown"));
  }
  loaded().push_back(canonical);
  EGOM2P_DEBUG("plugins: loaded {}", canonical);
  check_registries();
}

std::vector<std::string> plugins_from_environment() {
  std::vector<std::string> out;
  const char* env = std::getenv("EGOM2P_PLUGINS");
  if (!env) return out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<std::string> loaded_plugins() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return loaded();
}

void check_registries() {
  ModalityRegistry::global().check();
  DatasetAdapterRegistry::global().check();
  ConfigSectionRegistry::global().check();
}

}  // namespace egom2p
