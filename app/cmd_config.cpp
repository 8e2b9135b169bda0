// `egom2p config check FILE [--set k=v]...`: validates a config and prints it fully resolved.
#include "app/cli_common.h"

#include "framework/config/config.h"
#include "framework/runtime/log.h"

#include <fmt/format.h>

#include <cstdio>

namespace egom2p::app {

void add_cmd_config(CLI::App& app, GlobalOptions& global) {
  CLI::App* config = app.add_subcommand("config", "work with config files");
  config->require_subcommand(1);
  auto options = std::make_shared<ConfigOptions>();
  CLI::App* check =
      config->add_subcommand("check", "validate a config; print it fully resolved (defaults, base files, --set)");
  add_config_options(*check, *options, /*file_required=*/true);
  check->callback([&global, options] {
    apply_global_options(global);
    Config cfg = load_config(options->file, options->overrides);
    fmt::print("{}", cfg.dump());
    std::fflush(stdout);  // the dump whole before the log line on stderr, also when both go to one pipe
    log::info("config: {} is valid", options->file);
  });
}

}  // namespace egom2p::app
