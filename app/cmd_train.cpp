// `egom2p train --config configs/pretrain/<name>.yaml [--resume] [--init RUN] [--nproc N]`:
// multimodal masked pretraining of EgoM2P (pipeline/pretrain_run.h), in N local processes with
// --nproc.
#include "app/cli_common.h"
#include "app/local_launcher.h"
#include "framework/config/config.h"
#include "framework/distributed/distributed.h"
#include "pipeline/pretrain_run.h"

namespace egom2p::app {
namespace {

struct PretrainOptions {
  ConfigOptions config;
  PretrainRequest request;
  int64_t nproc = 1;
};

void run_train(const GlobalOptions& global, const PretrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  if (should_launch_ranks(o.nproc)) return run_local_ranks(o.nproc, config.section<DistributedConfig>("distributed"));
  run_pretrain(config, o.request);
}

}  // namespace

void add_cmd_train(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PretrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "multimodal masked pretraining of EgoM2P on a token database");
  add_config_options(*cmd, o->config, false);
  cmd->get_option("--config")->required();
  cmd->add_flag("--resume", o->request.resume, "continue from the newest checkpoint in `out`");
  cmd->add_option("--init", o->request.init,
                  "initialise the weights from a run folder's model.pt or a checkpoint (post-training)");
  add_nproc_option(*cmd, o->nproc);
  cmd->callback([&global, o] { run_train(global, *o); });
}

}  // namespace egom2p::app
