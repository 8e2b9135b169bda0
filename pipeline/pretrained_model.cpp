#include "pipeline/pretrained_model.h"

#include "framework/io/module_io.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "pipeline/pretrain_setup.h"

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>

namespace egom2p::pipeline {
namespace fs = std::filesystem;

int64_t PretrainedModel::decoding_steps(int64_t m, int64_t requested) const {
  return requested > 0 ? requested : modality(m).kind() == ModalityKind::kSequence ? 1 : 6;
}

std::vector<models::ChainStep> PretrainedModel::chain_steps(const std::vector<std::string>& via,
                                                            const models::GenerationOptions& options,
                                                            int64_t requested_steps) const {
  std::vector<models::ChainStep> steps;
  for (const std::string& name : via) {
    const int64_t m = modality_index(name);
    models::ChainStep step{m, options};
    step.options.steps =
        std::min(decoding_steps(m, requested_steps), model->modalities()[static_cast<size_t>(m)].posemb.size(0));
    step.options.seed = options.seed + 7919 * (steps.size() + 1);  // not the target's noise
    steps.push_back(step);
  }
  return steps;
}

int64_t PretrainedModel::modality_index(const std::string& name) const {
  const int64_t m = manifest.modality_index(name);
  if (m >= 0) return m;
  std::string names;
  for (const auto& info : manifest.modalities) names += (names.empty() ? "" : ", ") + info.name;
  throw UsageError(fmt::format("{}: the model has no modality '{}' (it has {})", run, name, names));
}

const Modality& PretrainedModel::modality(int64_t m) const {
  return config->modality(manifest.modalities.at(static_cast<size_t>(m)).name);
}

Tokenizer& PretrainedModel::tokenizer(int64_t m) const {
  EGOM2P_CHECK(static_cast<size_t>(m) < tokenizers.size() && tokenizers[static_cast<size_t>(m)].tokenizer, UsageError,
               "{}: tokenizers not loaded", run);
  return *tokenizers[static_cast<size_t>(m)].tokenizer;
}

at::Tensor PretrainedModel::encode_clips(int64_t m, const ClipSignal& clips) const {
  const c10::Device device = model->parameters().front().device();
  return tokenizer(m).encode(clips.values.to(device), clips.valid.to(device)).cpu();
}

at::Tensor PretrainedModel::encode_clip(int64_t m, const ClipSignal& signal) const {
  return encode_clips(m, ClipSignal{signal.values.unsqueeze(0), signal.valid.unsqueeze(0)})[0];
}

std::string resolve_beside(const std::string& path, const fs::path& run) {
  if (fs::path(path).is_relative() && !fs::exists(path) && fs::exists(run / path)) return (run / path).string();
  return path;
}

PretrainedModel load_pretrained(const std::string& run, c10::Device device,
                                const std::vector<std::string>& tokenizers) {
  PretrainedModel out;
  fs::path dir(run);
  if (fs::is_regular_file(dir)) dir = dir.parent_path();
  out.run = dir.string();
  const fs::path config_file = dir / "config.yaml",
                 weights = fs::is_regular_file(run) ? fs::path(run) : dir / "model.pt";
  EGOM2P_CHECK(fs::exists(config_file), IoError,
               "{}: not a pretraining run folder (no config.yaml; egom2p train writes it)", run);
  EGOM2P_CHECK(fs::exists(weights), IoError,
               "{}: no weights (train the run to its end, or pass a checkpoint's model.pt)", weights.string());
  out.config = std::make_unique<Config>(load_config(config_file.string()));
  const auto& pre = out.config->section<PretrainConfig>("pretrain");
  out.manifest = pretrain_tokens_manifest(*out.config, resolve_beside(pre.tokens, dir));
  out.tokenizers.resize(out.manifest.modalities.size());
  std::vector<Tokenizer*> loaded;
  if (out.config->section<models::EgoM2PConfig>("model").code_embeddings) {
    // Every tokenizer's code vectors build the model: load them now, each once.
    std::vector<std::string> all;
    for (const TokenModalityInfo& info : out.manifest.modalities)
      if (!info.tokenizer.empty()) all.push_back(info.name);
    load_tokenizers(out, all, device);
    for (const TrainedTokenizer& t : out.tokenizers) loaded.push_back(t.tokenizer.get());
  }
  out.model = build_model(*out.config, out.manifest.modalities, loaded);
  load_module(*out.model, weights.string());
  out.model->to(device);
  out.model->eval();
  load_tokenizers(out, tokenizers, device);
  return out;
}

void load_tokenizers(PretrainedModel& out, const std::vector<std::string>& names, c10::Device device) {
  const auto& pre = out.config->section<PretrainConfig>("pretrain");
  for (const std::string& name : names) {
    const int64_t m = out.modality_index(name);
    if (out.tokenizers[static_cast<size_t>(m)].tokenizer) continue;
    const TokenModalityInfo& info = out.manifest.modalities[static_cast<size_t>(m)];
    EGOM2P_CHECK(!info.tokenizer.empty(), UsageError,
                 "{}: the run has no {} tokenizer (an imported model: link one with egom2p import egom2p --tokenizer "
                 "{}=DIR, or give that modality as tokens, predict --input-tokens {}=FILE)",
                 out.run, name, name, name);
    out.tokenizers[static_cast<size_t>(m)] =
        load_manifest_tokenizer(info, device, "the token database " + pre.tokens + " was made with",
                                "re-tokenize and retrain, or restore that tokenizer");
  }
}

}  // namespace egom2p::pipeline
