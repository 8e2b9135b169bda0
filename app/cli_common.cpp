#include "app/cli_common.h"

#include "framework/plugins/plugin_loader.h"
#include "framework/runtime/log.h"

namespace egom2p::app {

namespace {
CLI::Validator number_check(bool (*ok)(double), const char* wanted, const char* name) {
  return CLI::Validator(
      [ok, wanted](std::string& text) -> std::string {
        size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size())
          return "expected a number " + std::string(wanted) + ", got '" + text + "'";
        return ok(v) ? std::string() : "must be " + std::string(wanted) + ", got " + text;
      },
      name);
}
}  // namespace

const CLI::Validator& positive_number() {
  static const CLI::Validator check = number_check([](double v) { return v > 0; }, "> 0", "POSITIVE");
  return check;
}

const CLI::Validator& non_negative_number() {
  static const CLI::Validator check = number_check([](double v) { return v >= 0; }, ">= 0", "NONNEGATIVE");
  return check;
}

void add_global_options(CLI::App& app, GlobalOptions& options) {
  app.add_option("--plugin", options.plugins, "load a plugin shared object (repeatable)")->type_name("FILE");
  app.add_flag("--debug", options.debug, "debug logs and full backtraces of internal errors");
  app.add_flag(
      "-v,--verbose", [&options](int64_t n) { options.verbosity += static_cast<int>(n); }, "more logging");
  app.add_flag(
      "-q,--quiet", [&options](int64_t n) { options.verbosity -= static_cast<int>(n); },
      "less logging (warnings and errors only)");
}

void apply_global_options(const GlobalOptions& options) {
  int level = static_cast<int>(log::Level::kInfo) + options.verbosity + (options.debug ? 1 : 0);
  level = std::clamp(level, static_cast<int>(log::Level::kError), static_cast<int>(log::Level::kDebug));
  log::set_level(static_cast<log::Level>(level));
  for (const auto& p : plugins_from_environment()) load_plugin(p);
  for (const auto& p : options.plugins) load_plugin(p);
  check_registries();
}

void add_config_options(CLI::App& cmd, ConfigOptions& options, bool file_required) {
  auto* file =
      cmd.add_option(file_required ? "config" : "--config", options.file, "YAML config file")->type_name("FILE");
  if (file_required) file->required();
  cmd.add_option("--set", options.overrides, "override a config key: --set runtime.threads=4")->type_name("KEY=VALUE");
}

}  // namespace egom2p::app
