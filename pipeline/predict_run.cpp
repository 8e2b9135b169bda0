#include "pipeline/predict_run.h"

#include "pipeline/official_tokenizer_run.h"
#include "pipeline/panel_video.h"
#include "pipeline/pretrained_model.h"

#include "framework/clips/clip_store.h"
#include "framework/io/npy_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/training/autocast_scope.h"
#include "framework/util/text_util.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <filesystem>
#include <optional>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// The checks that need no model: a wrong request costs nothing.
void check_request(const PredictRequest& o) {
  EGOM2P_CHECK(!o.input.empty() || !o.input_tokens.empty(), UsageError,
               "nothing to condition on: give --input (a clip or footage) and / or --input-tokens modality=FILE");
  EGOM2P_CHECK(o.input.empty() || fs::exists(o.input), IoError, "{}: no such clip folder or footage", o.input);
  for (const std::string& name : o.conditions)
    EGOM2P_CHECK(name != o.target, UsageError, "{} is both a condition and the target (--conditions)", name);
  for (const std::string& name : o.via)
    EGOM2P_CHECK(name != o.target && !contains(o.conditions, name), UsageError,
                 "--via {}: a modality on the way is neither a condition nor the target", name);
  EGOM2P_CHECK(o.samples % o.via_samples == 0, UsageError,
               "--via-samples {} does not divide --samples {}: expected a divisor", o.via_samples, o.samples);
}

/// The modality loose footage is read as: the request's, else the model's first video modality.
std::string footage_modality(const PredictRequest& o, const PretrainedModel& pm) {
  if (!o.footage_modality.empty()) return o.footage_modality;
  for (int64_t m = 0; m < pm.num_modalities(); ++m)
    if (pm.modality(m).kind() == ModalityKind::kVideo) return pm.modality(m).name();
  throw UsageError(fmt::format("{}: the model has no video modality to read footage {} as", o.checkpoint, o.input));
}

/// The inputs of one prediction: the conditions as tokens, and the signals they were read from.
struct PredictInputs {
  std::optional<Clip> clip;                             // when the input is a clip folder
  std::vector<std::string> read;                        // modalities read from the clip or footage
  std::vector<std::string> given;                       // modalities given as token files
  models::ClipTokens tokens;                            // per model modality; undefined = not a condition
  std::vector<std::pair<int64_t, ClipSignal>> signals;  // those read, for the visualization
};

/// "rgb=FILE" -> the modality's tokens [num_tokens] int64, checked against the model's layout.
void take_token_conditions(const PredictRequest& o, const PretrainedModel& pm, int64_t target, PredictInputs& in) {
  for (const std::string& entry : o.input_tokens) {
    const size_t eq = entry.find('=');
    EGOM2P_CHECK(eq != std::string::npos && eq > 0, UsageError, "--input-tokens '{}': expected modality=FILE", entry);
    const int64_t m = pm.modality_index(entry.substr(0, eq));
    EGOM2P_CHECK(m != target, UsageError, "--input-tokens {}: the target cannot be a condition", entry);
    in.tokens[static_cast<size_t>(m)] = read_token_file(entry.substr(eq + 1), pm.modality(m));
    in.given.push_back(pm.modality(m).name());
  }
}

/// The modalities read as signals: --conditions less those given as tokens; by default a clip's
/// every other modality, or the footage's one.
void choose_read_conditions(const PredictRequest& o, const PretrainedModel& pm, PredictInputs& in) {
  for (const std::string& name : o.conditions)
    if (!contains(in.given, name)) in.read.push_back(name);
  if (!o.conditions.empty() || o.input.empty()) return;
  if (!in.clip) {
    const std::string footage = footage_modality(o, pm);
    EGOM2P_CHECK(footage != o.target, UsageError, "{} is both the footage's modality and the target", footage);
    if (!contains(in.given, footage)) in.read.push_back(footage);
    return;
  }
  for (const auto& info : pm.manifest.modalities)
    if (info.name != o.target && in.clip->has(info.name) && !contains(in.given, info.name))
      in.read.push_back(info.name);
}

void tokenize_read_conditions(const PredictRequest& o, const PretrainedModel& pm, PredictInputs& in) {
  for (const std::string& name : in.read) {
    const int64_t m = pm.modality_index(name);
    const Modality& mod = pm.modality(m);
    ClipSignal s;
    if (in.clip) {
      EGOM2P_CHECK(in.clip->has(name), DataError, "{}: the clip has no {} to condition on", o.input, name);
      s = mod.read(*in.clip);
    } else {
      s = mod.read_footage(o.input, o.footage);
    }
    in.tokens[static_cast<size_t>(m)] = pm.encode_clip(m, s);
    in.signals.emplace_back(m, std::move(s));
  }
}

fs::path output_folder(const PredictRequest& o, const PredictInputs& in) {
  if (!o.out.empty()) return o.out;
  const std::string stem =
      in.clip ? in.clip->meta().clip_id
      : !o.input.empty()
          ? fs::path(o.input).stem().string()
          : fs::path(o.input_tokens.front().substr(o.input_tokens.front().find('=') + 1)).stem().string();
  return fs::path("predictions") / (stem + "-" + o.target);
}

/// tokens.npz (`arr_0` in the target's grid: int32 video ids as the official rgb token files,
/// int64 sequence ids as its camera and gaze ones) and, with save_logits, logits.npy (the first
/// step's conditional logits, [N, V] fp32, rows in position order) and logits_positions.npy.
void write_token_outputs(const fs::path& out, const Modality& target, const at::Tensor& codes,
                         const models::Generator& generator, bool save_logits, std::vector<std::string>& written) {
  write_npz((out / "tokens.npz").string(), {{"arr_0", official_token_array(target, codes[0])}});
  written.push_back((out / "tokens.npz").string());
  if (!save_logits) return;
  const at::Tensor positions = at::tensor(generator.last_steps().at(0).at(0), at::kLong);
  const at::Tensor order = positions.argsort();
  write_npy((out / "logits.npy").string(), generator.first_step_logits()[0].index_select(0, order).contiguous());
  write_npy((out / "logits_positions.npy").string(), positions.index_select(0, order));
  written.push_back((out / "logits.npy").string());
  written.push_back((out / "logits_positions.npy").string());
}

/// The prediction as a clip of the same id, in a clip-store layout, keeping the target's own
/// clip parameters if the source had them.
std::string write_prediction_clip(const fs::path& out, const Clip& source, const Modality& tm,
                                  const ClipSignal& prediction) {
  ClipMeta meta = source.meta();
  meta.modalities.clear();
  for (auto it = meta.params.begin(); it != meta.params.end();)
    it = it->first == tm.name() ? std::next(it) : meta.params.erase(it);
  ClipWriter w(out / "clips", meta);
  tm.write(w, prediction);
  w.commit();
  return w.final_dir().string();
}

/// The visualization: the video panels side by side (conditions, then the target), the target's
/// stream drawn over the first panel. Empty when there is no video to draw on.
std::string write_visualization(const fs::path& out, const PretrainedModel& pm, const PredictInputs& in,
                                const Modality& tm, const ClipSignal& prediction) {
  std::vector<Panel> panels;
  for (const auto& [m, s] : in.signals)
    if (pm.modality(m).kind() == ModalityKind::kVideo) panels.emplace_back(&pm.modality(m), &s);
  if (tm.kind() == ModalityKind::kVideo) panels.emplace_back(&tm, &prediction);
  if (panels.empty()) return "";
  const Panel stream{&tm, &prediction};
  const std::string path = (out / "visualization.mp4").string();
  write_panel_video(path, panels, tm.kind() == ModalityKind::kSequence ? &stream : nullptr);
  return path;
}

/// The target's files from the mean of the draws' decoded signals (one draw: itself).
void write_signal_outputs(const fs::path& out, const PretrainedModel& pm, int64_t target, const at::Tensor& codes,
                          c10::Device device, const PredictInputs& in, PredictResult& result) {
  const Modality& tm = pm.modality(target);
  const auto t0 = Clock::now();
  const at::Tensor values = pm.tokenizer(target).decode(codes.to(device)).to(at::kFloat).cpu().mean(0);
  result.detokenize_s = seconds_since(t0);
  // All of a prediction is valid: per frame for streams, per pixel for video (as depth reads).
  const bool sequence = tm.kind() == ModalityKind::kSequence;
  const at::Tensor valid = sequence ? at::ones({values.size(0)}, at::kBool)
                                    : at::ones({values.size(0), 1, values.size(2), values.size(3)}, at::kBool);
  const ClipSignal prediction{values, valid};
  for (const std::string& f : tm.export_files(prediction, out.string())) result.written.push_back(f);
  if (sequence) {  // as the official scripts write a decoded stream: [frames, C] float32
    write_npy((out / (tm.name() + ".npy")).string(), values.contiguous());
    result.written.push_back((out / (tm.name() + ".npy")).string());
  }
  if (in.clip) result.written.push_back(write_prediction_clip(out, *in.clip, tm, prediction));
  const std::string visualization = write_visualization(out, pm, in, tm, prediction);
  if (!visualization.empty()) result.written.push_back(visualization);
}

std::string describe(const PredictRequest& o, const PredictInputs& in, const at::Tensor& codes) {
  std::vector<std::string> all = in.read;
  all.insert(all.end(), in.given.begin(), in.given.end());
  const int64_t n = codes.size(1), steps = o.generation.steps;
  return fmt::format("{} from {} of {} ({} token{}, {} step{}, cfg {:g}{}{})", o.target, join(all, " + "),
                     o.input.empty() ? join(o.input_tokens, ", ") : o.input, n, n == 1 ? "" : "s", steps,
                     steps == 1 ? "" : "s", o.generation.cfg, o.via.empty() ? "" : ", via " + join(o.via, " -> "),
                     o.samples > 1 ? fmt::format(", mean of {} draws", o.samples) : "");
}
}  // namespace

PredictResult run_prediction(PredictRequest o, c10::Device device) {
  check_request(o);
  PretrainedModel pm = load_pretrained(o.checkpoint, device, {});
  const int64_t target = pm.modality_index(o.target);
  PredictInputs in;
  if (!o.input.empty() && fs::is_directory(o.input) && fs::exists(fs::path(o.input) / "meta.yaml"))
    in.clip = Clip::open(o.input);
  in.tokens.resize(static_cast<size_t>(pm.num_modalities()));
  take_token_conditions(o, pm, target, in);
  choose_read_conditions(o, pm, in);
  EGOM2P_CHECK(!in.read.empty() || !in.given.empty(), DataError,
               "{}: nothing to condition on (the clip has no modality but {})", o.input, o.target);
  // Tokenizers: those of the signals read, and the target's where the run has it (an imported
  // model without tokenizers predicts tokens only).
  std::vector<std::string> needed = in.read;
  const bool signals_out = !pm.manifest.modalities.at(static_cast<size_t>(target)).tokenizer.empty();
  if (signals_out) needed.push_back(o.target);
  load_tokenizers(pm, needed, device);

  torch::NoGradGuard no_grad;
  PredictResult result;
  auto t0 = Clock::now();
  tokenize_read_conditions(o, pm, in);
  result.tokenize_s = seconds_since(t0);
  o.generation.steps = pm.decoding_steps(target, o.steps);
  // One decode on the way is a single prediction's; several are draws, averaged over.
  const models::GenerationOptions single = o.generation;
  if (o.samples > 1) o.generation = models::averaged_draw_options(o.generation, o.sample_temperature);
  const std::vector<models::ChainStep> via = pm.chain_steps(o.via, o.via_samples > 1 ? o.generation : single, o.steps);
  models::Generator generator(pm.model);
  t0 = Clock::now();
  at::Tensor codes;
  {
    AutocastScope autocast(o.bf16);
    codes = generator.generate_samples({in.tokens}, target, o.generation, o.samples, via, o.via_samples).flatten(0, 1);
  }
  result.generate_s = seconds_since(t0);
  result.description = describe(o, in, codes);
  const fs::path out = output_folder(o, in);
  fs::create_directories(out);
  write_token_outputs(out, pm.modality(target), codes, generator, o.save_logits, result.written);
  if (signals_out) write_signal_outputs(out, pm, target, codes, device, in, result);
  return result;
}

}  // namespace egom2p::pipeline
