#include "pipeline/bench_tokens.h"

#include "framework/io/mapped_file.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/tokens/sample_stream.h"
#include "framework/tokens/token_store.h"
#include "pipeline/bench_sources.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <random>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;

constexpr int64_t kBenchDatasets = 4;

/// Random tokens, chunk by chunk, as egom2p tokenize would write them: `units` * 4 : 3 : 2 : 1
/// clips per dataset. Returns the tokens written.
int64_t write_random_database(const TokenDbBenchRequest& o, const std::vector<TokenModalityInfo>& mods, int64_t units,
                              uint64_t seed) {
  const auto num_mod = static_cast<int64_t>(mods.size());
  int64_t tokens_written = 0;
  TokenDatabaseWriter writer(o.out, mods, o.shard_clips, "(bench)");
  std::mt19937_64 rng(seed);
  for (int64_t d = 0; d < kBenchDatasets; ++d) {
    const std::string name = fmt::format("bench_{}", d);
    const int64_t clips = units * (kBenchDatasets - d);
    int64_t chunk = 0;
    for (int64_t first = 0; first < clips; first += o.shard_clips, ++chunk) {
      const int64_t n = std::min(o.shard_clips, clips - first);
      TokenChunkIndex index;
      std::vector<std::vector<uint16_t>> tokens(mods.size());
      for (int64_t c = 0; c < n; ++c) {
        index.ids.push_back(fmt::format("clip{:08d}", first + c));
        std::vector<int32_t> rows(static_cast<size_t>(num_mod), -1);
        for (int64_t m = 0; m < num_mod; ++m) {
          if (!bench_has(d, m, num_mod)) continue;
          const auto& layout = mods[static_cast<size_t>(m)].layout;
          auto& t = tokens[static_cast<size_t>(m)];
          rows[static_cast<size_t>(m)] = static_cast<int32_t>(t.size() / static_cast<size_t>(layout.num_tokens()));
          for (int64_t i = 0; i < layout.num_tokens(); ++i)
            t.push_back(static_cast<uint16_t>(rng() % static_cast<uint64_t>(layout.codebook_size)));
          tokens_written += layout.num_tokens();
        }
        index.rows.push_back(std::move(rows));
      }
      writer.write_chunk(name, "train", chunk, index, tokens);
    }
    writer.end_split(name, "train", chunk);
  }
  writer.finish();
  return tokens_written;
}

/// The database's size on disk, its files evicted from the page cache so that reads start cold.
int64_t evict_database(const std::string& root) {
  int64_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) {
      bytes += static_cast<int64_t>(e.file_size());
      evict_from_page_cache(e.path().string());
    }
  return bytes;
}

/// Random reads: clips drawn like the sampler draws them (dataset by size, clip uniform).
void bench_random_reads(const TokenDbBenchRequest& o, uint64_t seed, TokenDbBenchResult& r) {
  const auto t1 = std::chrono::steady_clock::now();
  const TokenDatabase db(o.out, "train");
  r.open_s = seconds_since(t1);
  const std::vector<int64_t> sizes = db.dataset_sizes();
  std::discrete_distribution<int64_t> pick(sizes.begin(), sizes.end());
  std::mt19937_64 rng(seed);
  const auto t2 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < o.samples; ++i) {
    const int64_t d = pick(rng);
    const int64_t c = std::uniform_int_distribution<int64_t>(0, sizes[static_cast<size_t>(d)] - 1)(rng);
    for (const auto& t : db.tokens(d, c))
      if (t.defined()) r.tokens_read += t.numel();
  }
  r.read_s = seconds_since(t2);
}

/// Clips per dataset 4 : 3 : 2 : 1, in units of (4, 3, 2, 1) clips, to write at least `target` tokens.
int64_t units_for(const std::vector<TokenModalityInfo>& mods, int64_t target) {
  const auto num_mod = static_cast<int64_t>(mods.size());
  int64_t per_unit = 0;
  for (int64_t d = 0; d < kBenchDatasets; ++d)
    for (int64_t m = 0; m < num_mod; ++m)
      if (bench_has(d, m, num_mod)) per_unit += (kBenchDatasets - d) * mods[static_cast<size_t>(m)].layout.num_tokens();
  return (target + per_unit - 1) / per_unit;
}

}  // namespace

TokenDbBenchResult bench_token_database(const Config& config, const TokenDbBenchRequest& request) {
  EGOM2P_CHECK(request.tokens > 0, UsageError, "bench tokendb: {} tokens: expected a positive count", request.tokens);
  TokenDbBenchResult r;
  r.start = memory_usage();
  const std::vector<TokenModalityInfo> mods = bench_modalities(config);
  r.num_modalities = static_cast<int64_t>(mods.size());
  r.datasets = kBenchDatasets;
  for (const auto& m : mods) r.modalities += (r.modalities.empty() ? "" : ", ") + m.name + " " + m.layout.grid_string();
  fs::remove_all(request.out);
  const auto t0 = std::chrono::steady_clock::now();
  r.tokens_written =
      write_random_database(request, mods, units_for(mods, request.tokens), static_cast<uint64_t>(config.seed));
  r.write_s = seconds_since(t0);
  r.bytes = evict_database(request.out);
  r.after_write = memory_usage();
  bench_random_reads(request, static_cast<uint64_t>(config.seed) + 1, r);
  r.end = memory_usage();
  return r;
}

SamplerBenchResult bench_sampler(const Config& config, const SamplerBenchRequest& request) {
  const SamplerConfig& sc = config.section<SamplerConfig>("sampler");
  std::unique_ptr<TokenSource> source;
  std::vector<std::string> names;
  if (request.db.empty()) {
    const std::vector<TokenModalityInfo> mods = bench_modalities(config);
    names = modality_names(mods);
    source = std::make_unique<RandomTokenSource>(mods, 500);
  } else {
    auto db = std::make_unique<TokenDatabase>(request.db, "train");
    names = db->manifest().modality_names();
    source = std::move(db);
  }
  const DirichletSampler sampler(sc, names);
  const SampleStream stream(*source, sampler, static_cast<uint64_t>(config.seed));
  SamplerBenchResult r;
  r.num_modalities = source->num_modalities();
  stream.batch(0, request.batch);  // warm-up
  auto t0 = std::chrono::steady_clock::now();
  for (int64_t s = 0; s < request.batches; ++s) stream.batch(s, request.batch);
  r.direct_s = seconds_since(t0);
  BatchLoader loader(stream, request.batch, 0, 1, 0);
  loader.next();
  t0 = std::chrono::steady_clock::now();
  for (int64_t s = 0; s < request.batches; ++s) loader.next();
  r.loaded_s = seconds_since(t0);
  return r;
}

}  // namespace egom2p::pipeline
