#pragma once
// `egom2p tokenizer train | eval` (design.md §5): a modality's tokenizer trained on the clips of a
// clip store with the shared trainer (data parallel over c10d when launched so), and its
// quantization error (the modality's metrics and codebook usage) on a split or on loose footage,
// with the reconstructions as the modality's files on request.

#include "framework/config/config.h"
#include "framework/modality/modality.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::pipeline {

/// Trains `tokenizer.modality`'s tokenizer into `out` (config.yaml, checkpoints/, train_log.csv,
/// tokenizer.pt); `resume` continues from the newest checkpoint. Progress on stdout (main rank).
void train_tokenizer(Config config, bool resume);

struct TokenizerEvalRequest {
  std::string checkpoint;            // weights; empty: <out>/tokenizer.pt
  std::string clips, split;          // empty: tokenizer.clips, tokenizer.val_split
  int64_t max_clips = 0;             // 0: all, else evenly spaced
  std::vector<std::string> footage;  // loose footage instead of a split, one clip each
  FootageOptions footage_options;
  std::string write_dir;    // empty: write nothing
  int64_t write_clips = 4;  // of a split, the first ones
};

/// Prints the quantization error of the trained tokenizer of `config` on the request's clips.
void evaluate_tokenizer(Config config, const TokenizerEvalRequest& request);

}  // namespace egom2p::pipeline
