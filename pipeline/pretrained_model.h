#pragma once
// What inference commands (`eval`, `predict`, `bench predict`) start from: a pretraining run
// folder (`out` of egom2p train: config.yaml + model.pt), the token database manifest it
// trained on, and the tokenizers that made that database, each checked to be the same one.

#include "framework/config/config.h"
#include "framework/tokens/token_store.h"
#include "models/egom2p_generator.h"
#include "models/egom2p_model.h"
#include "pipeline/tokenizer_setup.h"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace egom2p {
struct ClipSignal;  // framework/modality/clip_signal.h
}

namespace egom2p::pipeline {

struct PretrainedModel {
  std::unique_ptr<Config> config;            // the run's config.yaml
  std::string run;                           // the run folder
  TokenManifest manifest;                    // of its token database
  models::EgoM2P model{nullptr};             // weights loaded, eval mode, on the device
  std::vector<TrainedTokenizer> tokenizers;  // manifest order; those not asked for stay empty

  int64_t num_modalities() const { return static_cast<int64_t>(manifest.modalities.size()); }
  /// Manifest index of a modality; UsageError listing the model's modalities otherwise.
  int64_t modality_index(const std::string& name) const;
  /// The modality plugin as the run configured it.
  const Modality& modality(int64_t m) const;
  /// Decoding steps for modality m: `requested` when > 0, else 1 for a sequence and 6 for video
  /// (Ego's evaluation).
  int64_t decoding_steps(int64_t m, int64_t requested) const;
  /// The chain through `via` (modality names, in order) for chained generation: each with
  /// `options`' guidance and sampling, its decoding_steps (capped at its token count) and a seed of
  /// its own derived from `options.seed`.
  std::vector<models::ChainStep> chain_steps(const std::vector<std::string>& via,
                                             const models::GenerationOptions& options, int64_t requested_steps) const;
  /// The tokenizer of modality m (UsageError when load_pretrained was not asked for it).
  Tokenizer& tokenizer(int64_t m) const;
  /// Codes of one clip's signal ([num_tokens] int64 on the CPU) or of a stacked batch of clips
  /// ([N, num_tokens]), encoded on the model's device.
  at::Tensor encode_clip(int64_t m, const ClipSignal& signal) const;
  at::Tensor encode_clips(int64_t m, const ClipSignal& clips) const;
};

/// A relative path of a run's config (pretrain.tokens) as found: from the working directory, or
/// else beside the run's config.yaml (an imported run carries its own token manifest).
std::string resolve_beside(const std::string& path, const std::filesystem::path& run);

/// `run` is a run folder or its model.pt; the tokenizers of the modalities named in `tokenizers`
/// are loaded too. Errors name the folder and what is missing; a tokenizer whose weights changed
/// since the database was made is a DataError naming both.
PretrainedModel load_pretrained(const std::string& run, c10::Device device, const std::vector<std::string>& tokenizers);

/// Loads the tokenizers of these modalities into `model` (those loaded already are kept).
void load_tokenizers(PretrainedModel& model, const std::vector<std::string>& names, c10::Device device);

}  // namespace egom2p::pipeline
