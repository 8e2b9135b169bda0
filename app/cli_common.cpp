#include "app/cli_common.h"

#include "framework/log.h"
#include "framework/plugin_loader.h"

namespace egom2p::app {

void add_global_options(CLI::App& app, GlobalOptions& options) {
  app.add_option("--plugin", options.plugins, "load a plugin shared object (repeatable)")
      ->type_name("FILE");
  app.add_flag("--debug", options.debug, "debug logs and full backtraces of internal errors");
  app.add_flag("-v,--verbose", [&options](int64_t n) { options.verbosity += static_cast<int>(n); },
               "more logging");
  app.add_flag("-q,--quiet", [&options](int64_t n) { options.verbosity -= static_cast<int>(n); },
               "less logging (warnings and errors only)");
}

void apply_global_options(const GlobalOptions& options) {
  int level = static_cast<int>(log::Level::kInfo) + options.verbosity + (options.debug ? 1 : 0);
  level = std::clamp(level, static_cast<int>(log::Level::kError),
                     static_cast<int>(log::Level::kDebug));
  log::set_level(static_cast<log::Level>(level));
  for (const auto& p : plugins_from_environment()) load_plugin(p);
  for (const auto& p : options.plugins) load_plugin(p);
  check_registries();
}

void add_config_options(CLI::App& cmd, ConfigOptions& options, bool file_required) {
  auto* file = cmd.add_option(file_required ? "config" : "--config", options.file,
                              "YAML config file")
                   ->type_name("FILE");
  if (file_required) file->required();
  cmd.add_option("--set", options.overrides, "override a config key: --set runtime.threads=4")
      ->type_name("KEY=VALUE");
}

}  // namespace egom2p::app
