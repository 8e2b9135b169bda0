#pragma once
// `egom2p bench tokenizer` for a video modality: encode and decode clips/s and peak memory of the
// configured network in fp32 and in bf16 (same weights), and how far bf16's tokens and
// reconstruction are from fp32's on a clip (a real one with --input).

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::pipeline {

struct VideoTokenizerBenchOptions {
  std::string modality;            // a video modality
  std::string input;               // footage to encode (empty: a random clip)
  std::string tokenizer;           // a tokenizer folder to load (empty: the config's network, seeded random weights)
  std::string precision = "both";  // fp32 | bf16 | both
  int64_t batch = 1, repeats = 2;
};

/// The config is `file` with `overrides` (as the command line gives them).
void bench_video_tokenizer(const std::string& file, const std::vector<std::string>& overrides,
                           const VideoTokenizerBenchOptions& options);

}  // namespace egom2p::pipeline
