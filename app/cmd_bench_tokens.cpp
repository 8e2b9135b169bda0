// `egom2p bench tokendb` and `egom2p bench sampler`: the token database's write and random-read
// throughput with the memory it takes, and the rate of sampling + collation of training batches.
#include "app/cli_common.h"
#include "pipeline/bench_sources.h"

#include "framework/config/config.h"
#include "framework/config/size_literal.h"
#include "framework/io/mapped_file.h"
#include "framework/modality/modality.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/tokens/sample_stream.h"
#include "framework/tokens/token_store.h"

#include <ATen/ATen.h>
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <random>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;

std::string mb(int64_t bytes) { return fmt::format("{:.1f} MB", static_cast<double>(bytes) / 1e6); }

struct BenchTokenDbOptions {
  ConfigOptions config;
  std::string out = "runs/bench_tokendb";
  std::string tokens = "100M";
  int64_t samples = 20000;
  int64_t shard_clips = 4096;
  bool keep = false;
};

constexpr int64_t kBenchDatasets = 4;

/// Random tokens, chunk by chunk, as egom2p tokenize would write them: `units` * 4 : 3 : 2 : 1
/// clips per dataset. Returns the tokens written.
int64_t write_random_database(const BenchTokenDbOptions& o, const std::vector<TokenModalityInfo>& mods, int64_t units,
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
void bench_random_reads(const BenchTokenDbOptions& o, uint64_t seed) {
  const auto t1 = std::chrono::steady_clock::now();
  const TokenDatabase db(o.out, "train");
  const double open_s = seconds_since(t1);
  const std::vector<int64_t> sizes = db.dataset_sizes();
  std::discrete_distribution<int64_t> pick(sizes.begin(), sizes.end());
  std::mt19937_64 rng(seed);
  int64_t tokens_read = 0;
  const auto t2 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < o.samples; ++i) {
    const int64_t d = pick(rng);
    const int64_t c = std::uniform_int_distribution<int64_t>(0, sizes[static_cast<size_t>(d)] - 1)(rng);
    for (const auto& t : db.tokens(d, c))
      if (t.defined()) tokens_read += t.numel();
  }
  const double read_s = seconds_since(t2);
  fmt::print(
      "bench tokendb: opened in {:.3f} s; {} random clips (cold, shards checked on first use) in {:.2f} s: "
      "{:.0f} samples/s, {:.1f} M tokens/s\n",
      open_s, o.samples, read_s, static_cast<double>(o.samples) / read_s,
      static_cast<double>(tokens_read) / 1e6 / read_s);
}

void run_tokendb(const GlobalOptions& global, const BenchTokenDbOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const MemoryUsage baseline = memory_usage();  // the executable and its libraries (LibTorch)
  const auto target = parse_count(o.tokens);
  EGOM2P_CHECK(target && *target > 0, UsageError, "--tokens {}: expected a positive count (1e8, 100M)", o.tokens);
  const std::vector<TokenModalityInfo> mods = bench_modalities(config);
  const auto num_mod = static_cast<int64_t>(mods.size());
  // Clips per dataset 4 : 3 : 2 : 1 until the token target is met.
  int64_t per_unit = 0;
  for (int64_t d = 0; d < kBenchDatasets; ++d)
    for (int64_t m = 0; m < num_mod; ++m)
      if (bench_has(d, m, num_mod)) per_unit += (kBenchDatasets - d) * mods[static_cast<size_t>(m)].layout.num_tokens();
  const int64_t units = (*target + per_unit - 1) / per_unit;
  fs::remove_all(o.out);
  std::string described;
  for (const auto& m : mods) described += (described.empty() ? "" : ", ") + m.name + " " + m.layout.grid_string();
  fmt::print("bench tokendb: {} modalities ({}), {} datasets, >= {} tokens into {}\n", num_mod, described,
             kBenchDatasets, *target, o.out);

  const auto t0 = std::chrono::steady_clock::now();
  const int64_t tokens_written = write_random_database(o, mods, units, static_cast<uint64_t>(config.seed));
  const double write_s = seconds_since(t0);
  const int64_t bytes = evict_database(o.out);
  const MemoryUsage after_write = memory_usage();
  fmt::print("bench tokendb: wrote {} tokens ({} on disk) in {:.2f} s: {:.0f} MB/s, {:.1f} M tokens/s\n",
             tokens_written, mb(bytes), write_s, static_cast<double>(bytes) / 1e6 / write_s,
             static_cast<double>(tokens_written) / 1e6 / write_s);
  bench_random_reads(o, static_cast<uint64_t>(config.seed) + 1);
  const MemoryUsage end = memory_usage();
  fmt::print(
      "bench tokendb: peak RSS {} ({} after writing; {} at start: the executable and LibTorch), RSS now {} "
      "({} private, {} file-backed)\n",
      mb(end.peak_rss), mb(after_write.peak_rss), mb(baseline.rss), mb(end.rss), mb(end.rss_anon), mb(end.rss_file));
  fmt::print("bench tokendb: peak RSS grew {} over the start for a {} database ({:.1f} % of its size)\n",
             mb(end.peak_rss - baseline.rss), mb(bytes),
             100.0 * static_cast<double>(end.peak_rss - baseline.rss) / static_cast<double>(bytes));
  if (!o.keep) fs::remove_all(o.out);
}

struct BenchSamplerOptions {
  ConfigOptions config;
  std::string db;  // empty: random tokens in memory
  int64_t batch = 64;
  int64_t batches = 100;
};

void run_sampler(const GlobalOptions& global, const BenchSamplerOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const SamplerConfig& sc = config.section<SamplerConfig>("sampler");
  std::unique_ptr<TokenSource> source;
  std::vector<std::string> names;
  if (o.db.empty()) {
    const std::vector<TokenModalityInfo> mods = bench_modalities(config);
    names = modality_names(mods);
    source = std::make_unique<RandomTokenSource>(mods, 500);
  } else {
    auto db = std::make_unique<TokenDatabase>(o.db, "train");
    names = db->manifest().modality_names();
    source = std::move(db);
  }
  const DirichletSampler sampler(sc, names);
  const SampleStream stream(*source, sampler, static_cast<uint64_t>(config.seed));
  fmt::print("bench sampler: {} modalities from {}, budgets {} / {}, batch {}\n", source->num_modalities(),
             o.db.empty() ? "random tokens in memory" : o.db, sc.input_budget, sc.target_budget, o.batch);
  stream.batch(0, o.batch);  // warm-up
  auto t0 = std::chrono::steady_clock::now();
  for (int64_t s = 0; s < o.batches; ++s) stream.batch(s, o.batch);
  const double direct = seconds_since(t0);
  fmt::print("bench sampler: sampling + collation on the calling thread: {:.0f} samples/s ({:.2f} ms per batch)\n",
             static_cast<double>(o.batches * o.batch) / direct, 1e3 * direct / static_cast<double>(o.batches));
  BatchLoader loader(stream, o.batch, 0, 1, 0);
  loader.next();
  t0 = std::chrono::steady_clock::now();
  for (int64_t s = 0; s < o.batches; ++s) loader.next();
  const double loaded = seconds_since(t0);
  fmt::print("bench sampler: through the background loader: {:.0f} samples/s\n",
             static_cast<double>(o.batches * o.batch) / loaded);
}

}  // namespace

void add_bench_tokens(CLI::App& bench, GlobalOptions& global) {
  auto d = std::make_shared<BenchTokenDbOptions>();
  CLI::App* tokendb = bench.add_subcommand(
      "tokendb", "writes a token database of random tokens, reads random clips: MB/s, samples/s, peak RSS");
  add_config_options(*tokendb, d->config, /*file_required=*/false);
  tokendb->add_option("--out", d->out, "where the database is written (removed afterwards unless --keep)")
      ->capture_default_str();
  tokendb->add_option("--tokens", d->tokens, "at least this many tokens (1e8, 100M)")->capture_default_str();
  tokendb->add_option("--samples", d->samples, "random clips read")->check(positive_number())->capture_default_str();
  tokendb->add_option("--shard-clips", d->shard_clips, "clips per shard")
      ->check(positive_number())
      ->capture_default_str();
  tokendb->add_flag("--keep", d->keep, "keep the database");
  tokendb->callback([&global, d] { run_tokendb(global, *d); });

  auto s = std::make_shared<BenchSamplerOptions>();
  CLI::App* sampler = bench.add_subcommand("sampler", "samples/s of token sampling + collation into batches");
  add_config_options(*sampler, s->config, /*file_required=*/false);
  sampler->add_option("--db", s->db, "a token database (its train split); default: random tokens in memory");
  sampler->add_option("--batch", s->batch, "samples per batch")->check(positive_number())->capture_default_str();
  sampler->add_option("--batches", s->batches, "timed batches")->check(positive_number())->capture_default_str();
  sampler->callback([&global, s] { run_sampler(global, *s); });
}

}  // namespace egom2p::app
