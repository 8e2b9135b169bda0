#pragma once
// What `egom2p bench tokendb` and `egom2p bench sampler` measure: the token database's write
// and cold random-read throughput with the memory it takes, and the rate of sampling and
// collation of training batches, on the calling thread and through the background loader.

#include "framework/config/config.h"
#include "framework/runtime/runtime.h"

#include <cstdint>
#include <string>

namespace egom2p::pipeline {

struct TokenDbBenchRequest {
  std::string out = "runs/bench_tokendb";  // replaced if present
  int64_t tokens = 100'000'000;            // at least this many are written
  int64_t samples = 20000;                 // random clips read
  int64_t shard_clips = 4096;
};

struct TokenDbBenchResult {
  std::string modalities;  // "rgb 5x8x8, ..." in the database's order
  int64_t num_modalities = 0, datasets = 0;
  int64_t tokens_written = 0, bytes = 0, tokens_read = 0;
  double write_s = 0, open_s = 0, read_s = 0;
  MemoryUsage start, after_write, end;  // start: the executable and its libraries (LibTorch)
};

/// Writes a database of random tokens of every modality at the config's profile into
/// request.out (datasets of 4 : 3 : 2 : 1 clips, the smaller ones lacking a modality each),
/// evicts it from the page cache, and reads random clips as the sampler draws them.
TokenDbBenchResult bench_token_database(const Config& config, const TokenDbBenchRequest& request);

struct SamplerBenchRequest {
  std::string db;  // a token database; empty: random tokens in memory
  int64_t batch = 64, batches = 100;
};

struct SamplerBenchResult {
  int64_t num_modalities = 0;
  double direct_s = 0, loaded_s = 0;  // `batches` batches on the calling thread / via the loader
};

SamplerBenchResult bench_sampler(const Config& config, const SamplerBenchRequest& request);

}  // namespace egom2p::pipeline
