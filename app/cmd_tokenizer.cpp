// `egom2p tokenizer train|eval --config configs/tokenizers/<name>.yaml`: trains a modality's
// tokenizer on the clips of a clip store, and reports its quantization error (the paper's
// table: camera ATE / RTE / RRE, gaze MSE) with codebook usage.
#include "app/cli_common.h"
#include "app/local_launcher.h"
#include "pipeline/tokenizer_run.h"

#include "framework/config/config.h"
#include "framework/distributed/distributed.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct TrainOptions {
  ConfigOptions config;
  bool resume = false;
  int64_t nproc = 1;
};

void run_train(const GlobalOptions& global, const TrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  const auto& dc = config.section<DistributedConfig>("distributed");
  if (should_launch_ranks(o.nproc)) return run_local_ranks(o.nproc, dc);
  train_tokenizer(std::move(config), o.resume);
}

struct EvalOptions {
  ConfigOptions config;
  TokenizerEvalRequest request;
};

void run_eval(const GlobalOptions& global, const EvalOptions& o) {
  apply_global_options(global);
  evaluate_tokenizer(load_config(o.config.file, o.config.overrides), o.request);
}

}  // namespace

void add_cmd_tokenizer(CLI::App& app, GlobalOptions& global) {
  CLI::App* cmd = app.add_subcommand("tokenizer", "train, evaluate or run a modality tokenizer");
  cmd->require_subcommand(1);
  auto t = std::make_shared<TrainOptions>();
  CLI::App* train = cmd->add_subcommand("train", "train a stream tokenizer (Transformer VQ-VAE) on curated clips");
  add_config_options(*train, t->config, false);
  train->get_option("--config")->required();
  train->add_flag("--resume", t->resume, "continue from the newest checkpoint in `out`");
  add_nproc_option(*train, t->nproc);
  train->callback([&global, t] { run_train(global, *t); });
  auto e = std::make_shared<EvalOptions>();
  CLI::App* eval = cmd->add_subcommand("eval", "quantization error and codebook usage of a trained tokenizer");
  add_config_options(*eval, e->config, false);
  eval->get_option("--config")->required();
  eval->add_option("--checkpoint", e->request.checkpoint, "tokenizer weights (default: <out>/tokenizer.pt)");
  eval->add_option("--data", e->request.clips, "clip store root (default: tokenizer.clips)");
  eval->add_option("--split", e->request.split, "split to evaluate (default: tokenizer.val_split)");
  eval->add_option("--max-clips", e->request.max_clips,
                   "evaluate this many clips, evenly spaced over the split (default: all)")
      ->check(positive_number());
  eval->add_option("--footage", e->request.footage,
                   "real footage instead of a split: a video file, an image folder or one image (repeatable); "
                   "centre-cropped and resized to the profile, one clip each");
  eval->add_option("--depth-scale", e->request.footage_options.depth_scale,
                   "stored depth per metre of --footage depth images")
      ->capture_default_str();
  eval->add_option(
      "--write", e->request.write_dir,
      "write reconstructions into this folder: the modality's files per clip (a video: also side_by_side.mp4, "
      "input | reconstruction)");
  eval->add_option("--write-clips", e->request.write_clips,
                   "how many of the evaluated clips --write writes (the first ones)")
      ->check(positive_number())
      ->capture_default_str();
  eval->callback([&global, e] { run_eval(global, *e); });
  add_tokenizer_file_commands(*cmd, global);
}

}  // namespace egom2p::app
