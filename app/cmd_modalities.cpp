// `egom2p modalities`: the registered modality plugins and their token layouts.
#include "app/cli_common.h"

#include "framework/config/config.h"
#include "framework/modality/modality.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct ModalitiesOptions {
  ConfigOptions config;
  std::string profile;  // empty: every profile
};

void print_table(Config& config, const std::string& heading) {
  fmt::print("{}\n", heading);
  fmt::print("  {:<8} {:<8} {:<12} {:>3} {:>10} {:<8} {:>6} {:>7}  {}\n", "name", "kind", "frames@fps", "ch", "size",
             "grid", "tokens", "codes", "loaded from");
  for (const auto& m : config.modalities()) {
    const SignalShape s = m->signal();
    const TokenLayout l = m->layout();
    const std::string size = s.height ? fmt::format("{}x{}", s.height, s.width) : "-";
    fmt::print("  {:<8} {:<8} {:<12} {:>3} {:>10} {:<8} {:>6} {:>7}  {}\n", m->name(), to_string(m->kind()),
               fmt::format("{}@{:g}", s.num_frames, s.fps), s.channels, size, l.grid_string(), l.num_tokens(),
               l.codebook_size, ModalityRegistry::global().at(m->name()).origin);
  }
}

void run(const GlobalOptions& global, const ModalitiesOptions& options) {
  apply_global_options(global);
  std::vector<std::string> profiles;
  if (!options.profile.empty()) {
    profiles.push_back(to_string(parse_profile(options.profile)));
  } else if (!options.config.file.empty() || !options.config.overrides.empty()) {
    profiles.push_back("");  // as the config says
  } else {
    profiles = profile_names();
  }
  for (size_t i = 0; i < profiles.size(); ++i) {
    std::vector<std::string> overrides = options.config.overrides;
    if (!profiles[i].empty()) overrides.push_back("profile=" + profiles[i]);
    Config config = load_config(options.config.file, overrides);
    if (i) fmt::print("\n");
    print_table(config, fmt::format("profile {}:", config.profile));
  }
  fmt::print("\n");
  for (const auto* e : ModalityRegistry::global().entries()) fmt::print("  {:<8} {}\n", e->name, e->help);
}

}  // namespace

void add_cmd_modalities(CLI::App& app, GlobalOptions& global) {
  auto options = std::make_shared<ModalitiesOptions>();
  CLI::App* cmd = app.add_subcommand("modalities", "list the registered modality plugins");
  cmd->add_option("--profile", options->profile, "only this profile (tiny, base)");
  add_config_options(*cmd, options->config, /*file_required=*/false);
  cmd->callback([&global, options] { run(global, *options); });
}

}  // namespace egom2p::app
