#pragma once
// Any-to-any inference on one clip (design.md §11): the conditions read from a standardized clip
// folder, from loose footage standardized on the fly, or given as token files of the official
// format; the target decoded by the generator; its tokens, and where the run has the target's
// tokenizer its files, a clip folder and a visualization, written to one folder.

#include "framework/modality/modality.h"
#include "models/egom2p_generator.h"

#include <c10/core/Device.h>

#include <string>
#include <vector>

namespace egom2p::pipeline {

/// What to predict from what, and how to decode.
struct PredictRequest {
  std::string checkpoint;                 // pretraining run folder (config.yaml + model.pt)
  std::string input;                      // a clip folder or footage; may be empty with input_tokens
  std::vector<std::string> input_tokens;  // "rgb=FILE.npz": a condition given as tokens
  std::string target;
  std::string out;                      // empty: predictions/<clip>-<target>
  std::vector<std::string> conditions;  // empty: every other modality the clip has, or the footage's
  std::string footage_modality;         // what loose footage is; empty: the model's first video modality
  FootageOptions footage;
  models::GenerationOptions generation;
  int64_t steps = 0;             // 0: 1 for sequences, 6 for video
  std::vector<std::string> via;  // decoded on the way to the target, in order
  int64_t samples = 1;           // > 1: the mean of that many draws
  double sample_temperature = 1.0;
  int64_t via_samples = 1;   // decodes of the way per prediction, shared by the draws
  bool bf16 = true;          // the model's matmuls under bf16 autocast
  bool save_logits = false;  // also the first step's conditional logits
};

struct PredictResult {
  std::string description;  // "cam from rgb of CLIP (8 tokens, 1 step, cfg 2)"
  double tokenize_s = 0, generate_s = 0;
  double detokenize_s = -1;  // < 0: tokens only (the run has no tokenizer of the target)
  std::vector<std::string> written;
};

/// UsageError / DataError / IoError naming the option, file or modality at fault.
PredictResult run_prediction(PredictRequest request, c10::Device device);

}  // namespace egom2p::pipeline
