// `egom2p demo [--config configs/demo.yaml] [--quick] [--out DIR]`: the whole EgoM2P pipeline on
// the embedded synthetic data (pipeline/demo_run.h).
#include "app/cli_common.h"
#include "pipeline/demo_run.h"

namespace egom2p::app {

void add_cmd_demo(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<DemoRequest>();
  auto config = std::make_shared<ConfigOptions>();
  CLI::App* cmd =
      app.add_subcommand("demo",
                         "the whole pipeline on the synthetic data: synth, curate, tokenizers, tokenize, pretraining, "
                         "evaluation, reconstruction, report");
  add_config_options(*cmd, *config, false);
  cmd->add_flag("--quick", o->quick, "a shorter budget (demo.quick times every step budget, smaller data)");
  cmd->add_option("--out", o->out, "demo folder (default: the config's out; with --quick, it with _quick appended)");
  cmd->callback([&global, o, config] {
    apply_global_options(global);
    if (!config->file.empty()) o->config_file = config->file;
    o->overrides = config->overrides;
    run_demo(*o);
  });
}

}  // namespace egom2p::app
