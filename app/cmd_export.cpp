// `egom2p export --run RUN --format official --out checkpoint-main.pth`: a run's model as an
// official EgoM2P checkpoint, for the official Python code.
#include <fmt/format.h>

#include <memory>

#include "app/cli_common.h"
#include "framework/runtime/error.h"
#include "pipeline/official_egom2p_run.h"
#include "pipeline/official_tokenizer_run.h"

namespace egom2p::app {
namespace {

struct ExportOptions {
  std::string run, tokenizer, format = "official", out, model_name;
  ConfigOptions initialized;  // --init-config: a fresh model of that config instead of a run's
};

void run_export(const GlobalOptions& global, const ExportOptions& o) {
  apply_global_options(global);
  const int given = !o.run.empty() + !o.tokenizer.empty() + !o.initialized.file.empty();
  EGOM2P_CHECK(given == 1, UsageError, "export: give one of --run, --tokenizer and --init-config");
  if (!o.initialized.file.empty()) {
    const std::string name =
        export_initialized_official_egom2p(o.initialized.file, o.initialized.overrides, o.out, o.model_name);
    fmt::print("export: a freshly initialized {} ({}) -> {}\n", name, o.initialized.file, o.out);
    return;
  }
  if (!o.tokenizer.empty()) {
    export_official_vqvae(o.tokenizer, o.out);
    fmt::print("export: {} as an official tokenizer checkpoint -> {}\n", o.tokenizer, o.out);
    return;
  }
  const std::string name = export_official_egom2p(o.run, o.out, o.model_name);
  fmt::print("export: {} as the official {} -> {}\n", o.run, name, o.out);
}

}  // namespace

void add_cmd_export(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "a run's model as an official EgoM2P checkpoint (PyTorch .pth)");
  cmd->add_option("--run", o->run, "pretraining run folder (config.yaml + model.pt), trained or imported");
  cmd->add_option("--tokenizer", o->tokenizer, "or a camera / gaze tokenizer folder of layout official");
  cmd->add_option("--init-config", o->initialized.file,
                  "or a config: a freshly initialized model of its architecture (random weights), e.g. "
                  "configs/pretrain/official_base.yaml");
  cmd->add_option("--set", o->initialized.overrides, "with --init-config: a config override");
  cmd->add_option("--format", o->format, "official: torch.save of {'model', 'args'}, as the official code loads it")
      ->check(CLI::IsMember({"official"}));
  cmd->add_option("--out", o->out, "the .pth file to write")->required();
  cmd->add_option("--model-name", o->model_name,
                  "the official model name to record (default: from the width and depth, e.g. "
                  "egom2p_base_12e_12d_swiglu_nobias)");
  cmd->callback([&global, o] { run_export(global, *o); });
}

}  // namespace egom2p::app
