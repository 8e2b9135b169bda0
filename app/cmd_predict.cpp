// `egom2p predict --checkpoint RUN --input CLIP_OR_FOOTAGE --target cam|gaze|depth|rgb`: any-to-any
// inference on one clip. The input is a standardized clip folder (its other modalities
// condition), loose footage (a video file, an image folder, one image) read as rgb and
// standardized on the fly, or token files of the official format (--input-tokens rgb=FILE.npz).
// Writes the predicted tokens (tokens.npz, `arr_0`, as the official code's token files), the
// first step's logits on request, and, where the run has the target's tokenizer, the target's
// files (TUM + 4x4 CSV, gaze CSV, 16-bit depth frames + colour mp4, rgb mp4), the prediction as
// a clip folder (for `egom2p metrics`), and a visualization (the target over / beside the
// conditioning video).
#include "app/cli_common.h"
#include "pipeline/official_tokenizer_run.h"
#include "pipeline/panel_video.h"
#include "pipeline/pretrain_setup.h"
#include "pipeline/pretrained_model.h"

#include "framework/autocast_scope.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/config.h"
#include "framework/error.h"
#include "framework/modality.h"
#include "framework/npy_file.h"
#include "framework/runtime.h"
#include "framework/text_util.h"
#include "framework/tokenizer.h"
#include "models/egom2p_generator.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <filesystem>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct PredictOptions {
  ConfigOptions config;  // runtime settings (threads, device); the model's own config is the run's
  std::string checkpoint, input, target, out;
  std::vector<std::string> conditions;  // empty: every other modality the clip has
  std::string footage_modality = "rgb";
  FootageOptions footage;
  models::GenerationOptions generation;
  int64_t steps = 0;             // 0: 1 for sequences, 6 for video
  std::vector<std::string> via;  // decoded on the way to the target, in order
  int64_t samples = 1;           // > 1: the mean of that many draws
  double sample_temperature = 1.0;
  int64_t via_samples = 1;                // decodes of the way per prediction, shared by the draws
  bool bf16 = true;                       // the model's matmuls under bf16 autocast
  std::vector<std::string> input_tokens;  // "rgb=FILE.npz": a condition given as tokens
  bool save_logits = false;
};

/// "rgb=FILE" -> the modality's tokens [num_tokens] int64, checked against the model's layout.
at::Tensor read_condition_tokens(const PretrainedModel& pm, const std::string& entry, int64_t& m) {
  const size_t eq = entry.find('=');
  EGOM2P_CHECK(eq != std::string::npos && eq > 0, UsageError, "--input-tokens '{}': expected modality=FILE", entry);
  m = pm.modality_index(entry.substr(0, eq));
  return read_token_file(entry.substr(eq + 1), pm.modality(m));
}

bool has_tokenizer(const PretrainedModel& pm, int64_t m) {
  return !pm.manifest.modalities.at(static_cast<size_t>(m)).tokenizer.empty();
}

/// tokens.npz (`arr_0` in the target's grid: int32 video ids as the official rgb token files,
/// int64 sequence ids as its camera and gaze ones) and, with --save-logits, logits.npy (the first
/// step's conditional logits, [N, V] fp32, rows in position order) and logits_positions.npy.
std::vector<std::string> write_token_outputs(const fs::path& out, const PretrainedModel& pm, int64_t target,
                                             const at::Tensor& codes, const models::Generator& generator,
                                             bool save_logits) {
  std::vector<std::string> written;
  write_npz((out / "tokens.npz").string(), {{"arr_0", official_token_array(pm.modality(target), codes[0])}});
  written.push_back((out / "tokens.npz").string());
  if (save_logits) {
    const auto& steps = generator.last_steps();
    const at::Tensor positions = at::tensor(steps.at(0).at(0), at::kLong);
    const at::Tensor order = positions.argsort();
    write_npy((out / "logits.npy").string(), generator.first_step_logits()[0].index_select(0, order).contiguous());
    write_npy((out / "logits_positions.npy").string(), positions.index_select(0, order));
    written.push_back((out / "logits.npy").string());
    written.push_back((out / "logits_positions.npy").string());
  }
  return written;
}

void run_predict(const GlobalOptions& global, PredictOptions o) {
  apply_global_options(global);
  const Config runtime_config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(runtime_config.runtime, runtime_config.seed, "");
  EGOM2P_CHECK(!o.input.empty() || !o.input_tokens.empty(), UsageError,
               "nothing to condition on: give --input (a clip or footage) and / or --input-tokens modality=FILE");
  EGOM2P_CHECK(o.input.empty() || fs::exists(o.input), IoError, "{}: no such clip folder or footage", o.input);
  const bool is_clip = !o.input.empty() && fs::is_directory(o.input) && fs::exists(fs::path(o.input) / "meta.yaml");
  std::optional<Clip> clip;
  if (is_clip) clip = Clip::open(o.input);
  if (o.conditions.empty() && !is_clip && !o.input.empty()) o.conditions = {o.footage_modality};
  for (const std::string& name : o.conditions)
    EGOM2P_CHECK(name != o.target, UsageError,
                 "{} is both a condition and the target (--conditions, --footage-modality)", name);
  for (const std::string& name : o.via)
    EGOM2P_CHECK(name != o.target && std::find(o.conditions.begin(), o.conditions.end(), name) == o.conditions.end(),
                 UsageError, "--via {}: a modality on the way is neither a condition nor the target", name);
  // Before the model loads and the clip is read: a wrong count costs nothing.
  EGOM2P_CHECK(o.samples % o.via_samples == 0, UsageError,
               "--via-samples {} does not divide --samples {}: expected a divisor", o.via_samples, o.samples);
  // The model's modalities decide what can condition; a clip offers what it has.
  PretrainedModel pm = load_pretrained(o.checkpoint, rc.device, {});
  const int64_t target = pm.modality_index(o.target);
  models::ClipTokens conditions(static_cast<size_t>(pm.num_modalities()));
  std::vector<std::string> given;  // the modalities given as tokens
  for (const std::string& entry : o.input_tokens) {
    int64_t m = 0;
    const at::Tensor ids = read_condition_tokens(pm, entry, m);
    EGOM2P_CHECK(m != target, UsageError, "--input-tokens {}: the target cannot be a condition", entry);
    conditions[static_cast<size_t>(m)] = ids;
    given.push_back(pm.modality(m).name());
    o.conditions.erase(std::remove(o.conditions.begin(), o.conditions.end(), given.back()), o.conditions.end());
  }
  if (o.conditions.empty() && is_clip)
    for (const auto& info : pm.manifest.modalities)
      if (info.name != o.target && clip->has(info.name) &&
          std::find(given.begin(), given.end(), info.name) == given.end())
        o.conditions.push_back(info.name);
  EGOM2P_CHECK(!o.conditions.empty() || !given.empty(), DataError,
               "{}: nothing to condition on (the clip has no modality but {})", o.input, o.target);
  // Tokenizers: those of the signals read, and the target's where the run has it (an imported
  // model without tokenizers predicts tokens only).
  std::vector<std::string> needed = o.conditions;
  const bool signals_out = has_tokenizer(pm, target);
  if (signals_out) needed.push_back(o.target);
  load_tokenizers(pm, needed, rc.device);
  const Modality& tm = pm.modality(target);

  torch::NoGradGuard no_grad;
  const auto t0 = Clock::now();
  std::vector<std::pair<int64_t, ClipSignal>> inputs;
  for (const std::string& name : o.conditions) {
    const int64_t m = pm.modality_index(name);
    const Modality& mod = pm.modality(m);
    ClipSignal s;
    if (is_clip) {
      EGOM2P_CHECK(clip->has(name), DataError, "{}: the clip has no {} to condition on", o.input, name);
      s = mod.read(*clip);
    } else {
      s = mod.read_footage(o.input, o.footage);
    }
    conditions[static_cast<size_t>(m)] = pm.encode_clip(m, s);
    inputs.emplace_back(m, std::move(s));
  }
  const double t_tokenize = seconds_since(t0);
  o.generation.steps = pm.decoding_steps(target, o.steps);
  // One decode on the way is a single prediction's; several are draws, averaged over.
  const models::GenerationOptions single = o.generation;
  if (o.samples > 1) o.generation = models::averaged_draw_options(o.generation, o.sample_temperature);
  const std::vector<models::ChainStep> via = pm.chain_steps(o.via, o.via_samples > 1 ? o.generation : single, o.steps);
  models::Generator generator(pm.model);
  const auto t1 = Clock::now();
  at::Tensor codes;
  {
    AutocastScope autocast(o.bf16);
    codes = generator.generate_samples({conditions}, target, o.generation, o.samples, via, o.via_samples).flatten(0, 1);
  }
  const double t_generate = seconds_since(t1);
  std::vector<std::string> all_conditions = o.conditions;
  all_conditions.insert(all_conditions.end(), given.begin(), given.end());
  const std::string stem =
      is_clip ? clip->meta().clip_id
      : !o.input.empty()
          ? fs::path(o.input).stem().string()
          : fs::path(o.input_tokens.front().substr(o.input_tokens.front().find('=') + 1)).stem().string();
  const fs::path out = o.out.empty() ? fs::path("predictions") / (stem + "-" + o.target) : fs::path(o.out);
  fs::create_directories(out);
  std::vector<std::string> written = write_token_outputs(out, pm, target, codes, generator, o.save_logits);
  auto summary = [&] {
    fmt::print("predict: {} from {} of {} ({} token{}, {} step{}, cfg {:g}{}{})\n", o.target,
               join(all_conditions, " + "), o.input.empty() ? join(o.input_tokens, ", ") : o.input, codes.size(1),
               codes.size(1) == 1 ? "" : "s", o.generation.steps, o.generation.steps == 1 ? "" : "s", o.generation.cfg,
               o.via.empty() ? "" : ", via " + join(o.via, " -> "),
               o.samples > 1 ? fmt::format(", mean of {} draws", o.samples) : "");
  };
  if (!signals_out) {
    summary();
    fmt::print("predict: tokenize {:.3f} s, model {:.3f} s (tokens only: the run has no {} tokenizer)\n", t_tokenize,
               t_generate, o.target);
    for (const auto& w : written) fmt::print("predict: wrote {}\n", w);
    return;
  }
  const auto t2 = Clock::now();
  // The mean of the draws' decoded signals (one draw: itself).
  const at::Tensor values = pm.tokenizer(target).decode(codes.to(rc.device)).to(at::kFloat).cpu().mean(0);
  const double t_detokenize = seconds_since(t2);
  // All of a prediction is valid: per frame for streams, per pixel for video (as depth reads).
  const at::Tensor valid = tm.kind() == ModalityKind::kSequence
                               ? at::ones({values.size(0)}, at::kBool)
                               : at::ones({values.size(0), 1, values.size(2), values.size(3)}, at::kBool);
  ClipSignal prediction{values, valid};
  for (const std::string& f : tm.export_files(prediction, out.string())) written.push_back(f);
  if (tm.kind() == ModalityKind::kSequence) {  // as the official scripts write a decoded stream: [frames, C] float32
    write_npy((out / (o.target + ".npy")).string(), values.contiguous());
    written.push_back((out / (o.target + ".npy")).string());
  }
  if (is_clip) {  // the prediction as a clip of the same id, in a clip-store layout
    ClipMeta meta = clip->meta();
    meta.modalities.clear();
    for (auto it = meta.params.begin(); it != meta.params.end();)  // the target's own, if the source had one
      it = it->first == o.target ? std::next(it) : meta.params.erase(it);
    ClipWriter w(out / "clips", meta);
    tm.write(w, prediction);
    w.commit();
    written.push_back(w.final_dir().string());
  }
  // The visualization: the video panels side by side (conditions, then the target), the target's
  // stream drawn over the first panel.
  std::vector<Panel> panels;
  for (const auto& [m, s] : inputs)
    if (pm.modality(m).kind() == ModalityKind::kVideo) panels.emplace_back(&pm.modality(m), &s);
  if (tm.kind() == ModalityKind::kVideo) panels.emplace_back(&tm, &prediction);
  if (!panels.empty()) {
    const Panel stream{&tm, &prediction};
    write_panel_video((out / "visualization.mp4").string(), panels,
                      tm.kind() == ModalityKind::kSequence ? &stream : nullptr);
    written.push_back((out / "visualization.mp4").string());
  }
  summary();
  fmt::print("predict: tokenize {:.3f} s, model {:.3f} s, detokenize {:.3f} s: {:.3f} s in all\n", t_tokenize,
             t_generate, t_detokenize, t_tokenize + t_generate + t_detokenize);
  for (const auto& w : written) fmt::print("predict: wrote {}\n", w);
}

}  // namespace

void add_cmd_predict(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PredictOptions>();
  CLI::App* cmd = app.add_subcommand("predict", "any-to-any inference on one clip or loose footage");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--checkpoint", o->checkpoint, "pretraining run folder (config.yaml + model.pt)")->required();
  cmd->add_option("--input", o->input, "a clip folder, or footage: a video file, an image folder, one image");
  cmd->add_option(
      "--input-tokens", o->input_tokens,
      "a condition as token ids, modality=FILE: an .npz (its arr_0, e.g. the official int32 [5, 32, 32] rgb "
      "tokens) or .npy, in any shape of the modality's token count (repeatable)");
  cmd->add_flag("--save-logits", o->save_logits,
                "also write the first decoding step's conditional logits: logits.npy [N, V] fp32, rows in position "
                "order (logits_positions.npy)");
  cmd->add_option("--sampling", o->generation.sampling,
                  "egom2p, or official: the official sampler's random draws (with --fp32, its tokens)")
      ->check(CLI::IsMember({"egom2p", "official"}));
  cmd->add_option("--target", o->target, "the modality to predict (cam, gaze, depth, rgb)")->required();
  cmd->add_option("--out", o->out, "output folder (default predictions/<clip>-<target>)");
  cmd->add_option("--conditions", o->conditions, "conditioning modalities (default: all others the clip has)")
      ->delimiter(',');
  cmd->add_option("--footage-modality", o->footage_modality, "what loose footage is (rgb or depth)");
  cmd->add_flag("--grey-depth", o->footage.grey_depth,
                "depth footage is an 8-bit grey video of normalized depth (the official EgoM2P depth videos, e.g. "
                "dep2rgb_holo.mp4), read as the official pipeline reads it");
  cmd->add_option("--steps", o->steps, "decoding steps (default 1 for gaze / cam, 6 for video)")
      ->check(non_negative_number());
  cmd->add_option("--cfg", o->generation.cfg, "classifier-free guidance w (1 = none)");
  cmd->add_option("--top-p", o->generation.top_p, "nucleus sampling mass (1 = off)");
  cmd->add_option("--top-k", o->generation.top_k, "keep the k most likely codes (0 = off)");
  cmd->add_option("--temperature", o->generation.temperature, "sampling temperature (0 = argmax)");
  cmd->add_option("--schedule", o->generation.schedule, "tokens per step: linear | cosine")
      ->check(CLI::IsMember({"linear", "cosine"}));
  cmd->add_option("--seed", o->generation.seed, "sampling seed");
  cmd->add_option("--via", o->via, "modalities decoded first, in order, each joining the conditions (e.g. cam)")
      ->delimiter(',');
  cmd->add_option("--samples", o->samples, "the mean of this many draws (the estimate squared errors reward)")
      ->check(positive_number());
  cmd->add_option("--sample-temperature", o->sample_temperature, "temperature of those draws (no top-p / top-k)")
      ->check(positive_number());
  cmd->add_option("--via-samples", o->via_samples,
                  "decodes of the --via modalities, each shared by --samples / this many draws (1: one decode at "
                  "--temperature / --top-p; --samples: each draw its own chain)")
      ->check(positive_number());
  cmd->add_flag("!--fp32", o->bf16, "run the model in fp32 (default: bf16 autocast, as pretraining)");
  cmd->callback([&global, o] { run_predict(global, *o); });
}

}  // namespace egom2p::app
