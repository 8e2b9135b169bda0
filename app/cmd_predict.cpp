// `egom2p predict --checkpoint RUN --input CLIP_OR_FOOTAGE --target MODALITY`: any-to-any
// inference on one clip. The input is a standardized clip folder (its other modalities
// condition), loose footage (a video file, an image folder, one image) read as the model's first
// video modality (rgb) and standardized on the fly, or token files of the official format (--input-tokens
// rgb=FILE.npz). Writes the predicted tokens (tokens.npz, `arr_0`, as the official code's token files), the first
// step's logits on request, and, where the run has the target's tokenizer, the target's files (TUM + 4x4 CSV, gaze CSV,
// 16-bit depth frames + colour mp4, rgb mp4), the prediction as a clip folder (for `egom2p metrics`), and a
// visualization (the target over / beside the conditioning video).
#include "app/cli_common.h"
#include "pipeline/predict_run.h"

#include "framework/config/config.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct PredictOptions {
  ConfigOptions config;  // runtime settings (threads, device); the model's own config is the run's
  PredictRequest request;
};

void run_predict(const GlobalOptions& global, const PredictOptions& o) {
  apply_global_options(global);
  const Config runtime_config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(runtime_config.runtime, runtime_config.seed, "");
  const PredictResult r = run_prediction(o.request, rc.device);
  fmt::print("predict: {}\n", r.description);
  if (r.detokenize_s < 0)
    fmt::print("predict: tokenize {:.3f} s, model {:.3f} s (tokens only: the run has no {} tokenizer)\n", r.tokenize_s,
               r.generate_s, o.request.target);
  else
    fmt::print("predict: tokenize {:.3f} s, model {:.3f} s, detokenize {:.3f} s: {:.3f} s in all\n", r.tokenize_s,
               r.generate_s, r.detokenize_s, r.tokenize_s + r.generate_s + r.detokenize_s);
  for (const auto& w : r.written) fmt::print("predict: wrote {}\n", w);
}

}  // namespace

void add_cmd_predict(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PredictOptions>();
  CLI::App* cmd = app.add_subcommand("predict", "any-to-any inference on one clip or loose footage");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--checkpoint", o->request.checkpoint, "pretraining run folder (config.yaml + model.pt)")->required();
  cmd->add_option("--input", o->request.input, "a clip folder, or footage: a video file, an image folder, one image");
  cmd->add_option(
      "--input-tokens", o->request.input_tokens,
      "a condition as token ids, modality=FILE: an .npz (its arr_0, e.g. the official int32 [5, 32, 32] rgb "
      "tokens) or .npy, in any shape of the modality's token count (repeatable)");
  cmd->add_flag("--save-logits", o->request.save_logits,
                "also write the first decoding step's conditional logits: logits.npy [N, V] fp32, rows in position "
                "order (logits_positions.npy)");
  cmd->add_option("--sampling", o->request.generation.sampling,
                  "egom2p, or official: the official sampler's random draws (with --fp32, its tokens)")
      ->check(CLI::IsMember({"egom2p", "official"}));
  cmd->add_option("--target", o->request.target, "the modality to predict (one of the model's, e.g. cam)")->required();
  cmd->add_option("--out", o->request.out, "output folder (default predictions/<clip>-<target>)");
  cmd->add_option("--conditions", o->request.conditions, "conditioning modalities (default: all others the clip has)")
      ->delimiter(',');
  cmd->add_option("--footage-modality", o->request.footage_modality,
                  "what loose footage is (a video modality of the model; default its first, e.g. rgb)");
  cmd->add_flag("--grey-depth", o->request.footage.grey_depth,
                "depth footage is an 8-bit grey video of normalized depth (the official EgoM2P depth videos, e.g. "
                "dep2rgb_holo.mp4), read as the official pipeline reads it");
  cmd->add_option("--steps", o->request.steps, "decoding steps (default 1 for gaze / cam, 6 for video)")
      ->check(non_negative_number());
  cmd->add_option("--cfg", o->request.generation.cfg, "classifier-free guidance w (1 = none)");
  cmd->add_option("--top-p", o->request.generation.top_p, "nucleus sampling mass (1 = off)");
  cmd->add_option("--top-k", o->request.generation.top_k, "keep the k most likely codes (0 = off)");
  cmd->add_option("--temperature", o->request.generation.temperature, "sampling temperature (0 = argmax)");
  cmd->add_option("--schedule", o->request.generation.schedule, "tokens per step: linear | cosine")
      ->check(CLI::IsMember({"linear", "cosine"}));
  cmd->add_option("--seed", o->request.generation.seed, "sampling seed");
  cmd->add_option("--via", o->request.via, "modalities decoded first, in order, each joining the conditions (e.g. cam)")
      ->delimiter(',');
  cmd->add_option("--samples", o->request.samples, "the mean of this many draws (the estimate squared errors reward)")
      ->check(positive_number());
  cmd->add_option("--sample-temperature", o->request.sample_temperature,
                  "temperature of those draws (no top-p / top-k)")
      ->check(positive_number());
  cmd->add_option("--via-samples", o->request.via_samples,
                  "decodes of the --via modalities, each shared by --samples / this many draws (1: one decode at "
                  "--temperature / --top-p; --samples: each draw its own chain)")
      ->check(positive_number());
  cmd->add_flag("!--fp32", o->request.bf16, "run the model in fp32 (default: bf16 autocast, as pretraining)");
  cmd->callback([&global, o] { run_predict(global, *o); });
}

}  // namespace egom2p::app
