// `egom2p import egom2p --checkpoint checkpoint-main.pth --out RUN`: an official EgoM2P
// checkpoint as a run folder that predict, eval, bench predict and train --init take.
#include <fmt/format.h>

#include <memory>

#include "app/cli_common.h"
#include "pipeline/official_cosmos_run.h"
#include "pipeline/official_egom2p_run.h"
#include "pipeline/official_tokenizer_run.h"

namespace egom2p::app {
namespace {

struct ImportModelOptions {
  std::string checkpoint, out;
  std::vector<std::string> overrides, tokenizers;
};

struct ImportTokenizerOptions {
  std::string modality, checkpoint, out;
};

void run_import_model(const GlobalOptions& global, const ImportModelOptions& o) {
  apply_global_options(global);
  const ImportReport r = import_official_egom2p(o.checkpoint, o.out, o.overrides, o.tokenizers);
  fmt::print("import: {} ({:.1f}M parameters; {}) -> {}\n", r.model_name, static_cast<double>(r.parameters) / 1e6,
             r.modalities, o.out);
}

void run_import_cosmos(const GlobalOptions& global, const CosmosImportOptions& o) {
  apply_global_options(global);
  fmt::print("import: {} -> {}\n", import_official_cosmos(o), o.out);
}

void run_import_tokenizer(const GlobalOptions& global, const ImportTokenizerOptions& o) {
  apply_global_options(global);
  fmt::print("import: {} -> {}\n", import_official_vqvae(o.modality, o.checkpoint, o.out), o.out);
}

}  // namespace

void add_cmd_import(CLI::App& app, GlobalOptions& global) {
  CLI::App* cmd = app.add_subcommand("import", "official EgoM2P weights as this project's run and tokenizer folders");
  cmd->require_subcommand(1);
  auto model = std::make_shared<ImportModelOptions>();
  CLI::App* m = cmd->add_subcommand("egom2p", "an official EgoM2P checkpoint (checkpoint-main.pth) -> a run folder");
  m->add_option("--checkpoint", model->checkpoint, "the official checkpoint (torch.save of {'model', 'args', ...})")
      ->required();
  m->add_option("--out", model->out, "the run folder to write")->required();
  m->add_option("--set", model->overrides, "a config setting of the run, e.g. runtime.threads=2");
  m->add_option("--tokenizer", model->tokenizers,
                "modality=DIR: a tokenizer folder (egom2p import vqvae, tokenizer train) the run "
                "decodes that "
                "modality's tokens with (repeatable; without one, predict writes that modality's "
                "tokens only)");
  m->callback([&global, model] { run_import_model(global, *model); });
  auto tok = std::make_shared<ImportTokenizerOptions>();
  CLI::App* v = cmd->add_subcommand("vqvae",
                                    "an official camera or gaze tokenizer (checkpoint-cam.pth, "
                                    "checkpoint-gaze.pth) -> a tokenizer folder");
  v->add_option("--modality", tok->modality, "cam or gaze")->required()->check(CLI::IsMember({"cam", "gaze"}));
  v->add_option("--checkpoint", tok->checkpoint, "the official tokenizer checkpoint")->required();
  v->add_option("--out", tok->out, "the tokenizer folder to write (config.yaml + tokenizer.pt)")->required();
  v->callback([&global, tok] { run_import_tokenizer(global, *tok); });
  auto cosmos = std::make_shared<CosmosImportOptions>();
  CLI::App* c = cmd->add_subcommand(
      "cosmos",
      "NVIDIA's Cosmos DV video tokenizer (encoder.jit + decoder.jit, e.g. Cosmos-0.1-Tokenizer-DV4x8x8) -> "
      "a tokenizer folder for rgb or depth (the archives are read, never run)");
  c->add_option("--encoder", cosmos->encoder, "the released encoder.jit")->required();
  c->add_option("--decoder", cosmos->decoder, "the released decoder.jit")->required();
  c->add_option("--modality", cosmos->modality, "rgb, or depth (its grey video on three channels, as EgoM2P's)")
      ->required()
      ->check(CLI::IsMember({"rgb", "depth"}));
  c->add_option("--out", cosmos->out, "the tokenizer folder to write (config.yaml + tokenizer.pt)")->required();
  c->add_option("--spatial-compression", cosmos->spatial_compression,
                "pixels per token side (the release's name: DV4x8x8 -> 8)")
      ->check(CLI::IsMember({8, 16}));
  c->add_option("--temporal-compression", cosmos->temporal_compression, "frames per latent frame (DV4x8x8 -> 4)")
      ->check(CLI::IsMember({4, 8}));
  c->callback([&global, cosmos] { run_import_cosmos(global, *cosmos); });
}

}  // namespace egom2p::app
