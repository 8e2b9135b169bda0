#pragma once
// `egom2p tokenize`'s work: every clip of a clip store through the tokenizer of each modality it
// has, into a token database (token_store.h). Chunk by chunk, so a stopped run resumes at the
// first unfinished chunk; within a chunk, clips are read on worker threads and encoded in batches.

#include "framework/tokens/token_store.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

class Modality;
class Tokenizer;

/// One modality to tokenize: its plugin (reads clips) and trained tokenizer.
struct TokenizerBinding {
  const Modality* modality = nullptr;
  Tokenizer* tokenizer = nullptr;
  TokenModalityInfo info;  // name, layout, tokenizer files and id (for the manifest)
};

struct TokenizeOptions {
  std::vector<std::string> datasets;  // empty: every dataset of the store
  std::vector<std::string> splits{"train", "val"};
  int64_t batch_size = 16;  // clips per encode call
  int64_t shard_clips = 4096;
  int64_t workers = 1;  // clip-reading threads
  bool progress = true;
};

struct TokenizeSummary {
  int64_t clips = 0, chunks_written = 0, chunks_existing = 0;
  std::vector<int64_t> tokens;                       // per binding
  std::vector<double> read_seconds, encode_seconds;  // per binding: reading clips, the tokenizer
  double seconds = 0;
};

/// Tokenizes into `db`, continuing an unfinished database made with the same tokenizers.
TokenizeSummary tokenize_clip_store(const std::string& clip_root, const std::string& db,
                                    const std::vector<TokenizerBinding>& bindings, const TokenizeOptions& options);

}  // namespace egom2p
