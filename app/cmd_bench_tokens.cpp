// `egom2p bench tokendb` and `egom2p bench sampler`: the token database's write and random-read
// throughput with the memory it takes, and the rate of sampling + collation of training batches.
#include "app/cli_common.h"
#include "pipeline/bench_tokens.h"

#include "framework/config/config.h"
#include "framework/config/size_literal.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/dirichlet_sampler.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::app {
namespace {

std::string mb(int64_t bytes) { return fmt::format("{:.1f} MB", static_cast<double>(bytes) / 1e6); }

struct BenchTokenDbOptions {
  ConfigOptions config;
  pipeline::TokenDbBenchRequest request;  // its tokens from `tokens`
  std::string tokens = "100M";
  bool keep = false;
};

void print_tokendb(const pipeline::TokenDbBenchRequest& o, const pipeline::TokenDbBenchResult& r) {
  fmt::print("bench tokendb: wrote {} tokens ({} on disk) in {:.2f} s: {:.0f} MB/s, {:.1f} M tokens/s\n",
             r.tokens_written, mb(r.bytes), r.write_s, static_cast<double>(r.bytes) / 1e6 / r.write_s,
             static_cast<double>(r.tokens_written) / 1e6 / r.write_s);
  fmt::print(
      "bench tokendb: opened in {:.3f} s; {} random clips (cold, shards checked on first use) in {:.2f} s: "
      "{:.0f} samples/s, {:.1f} M tokens/s\n",
      r.open_s, o.samples, r.read_s, static_cast<double>(o.samples) / r.read_s,
      static_cast<double>(r.tokens_read) / 1e6 / r.read_s);
  const MemoryUsage& end = r.end;
  fmt::print(
      "bench tokendb: peak RSS {} ({} after writing; {} at start: the executable and LibTorch), RSS now {} "
      "({} private, {} file-backed)\n",
      mb(end.peak_rss), mb(r.after_write.peak_rss), mb(r.start.rss), mb(end.rss), mb(end.rss_anon), mb(end.rss_file));
  fmt::print("bench tokendb: peak RSS grew {} over the start for a {} database ({:.1f} % of its size)\n",
             mb(end.peak_rss - r.start.rss), mb(r.bytes),
             100.0 * static_cast<double>(end.peak_rss - r.start.rss) / static_cast<double>(r.bytes));
}

void run_tokendb(const GlobalOptions& global, const BenchTokenDbOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const auto target = parse_count(o.tokens);
  EGOM2P_CHECK(target && *target > 0, UsageError, "--tokens {}: expected a positive count (1e8, 100M)", o.tokens);
  pipeline::TokenDbBenchRequest request = o.request;
  request.tokens = *target;
  fmt::print("bench tokendb: >= {} tokens of every modality into {}\n", *target, request.out);
  const pipeline::TokenDbBenchResult r = pipeline::bench_token_database(config, request);
  fmt::print("bench tokendb: {} modalities ({}), {} datasets\n", r.num_modalities, r.modalities, r.datasets);
  print_tokendb(request, r);
  if (!o.keep) std::filesystem::remove_all(request.out);
}

struct BenchSamplerOptions {
  ConfigOptions config;
  pipeline::SamplerBenchRequest request;
};

void run_sampler(const GlobalOptions& global, const BenchSamplerOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const SamplerConfig& sc = config.section<SamplerConfig>("sampler");
  const pipeline::SamplerBenchRequest& q = o.request;
  const pipeline::SamplerBenchResult r = pipeline::bench_sampler(config, q);
  fmt::print("bench sampler: {} modalities from {}, budgets {} / {}, batch {}\n", r.num_modalities,
             q.db.empty() ? "random tokens in memory" : q.db, sc.input_budget, sc.target_budget, q.batch);
  const double samples = static_cast<double>(q.batches * q.batch);
  fmt::print("bench sampler: sampling + collation on the calling thread: {:.0f} samples/s ({:.2f} ms per batch)\n",
             samples / r.direct_s, 1e3 * r.direct_s / static_cast<double>(q.batches));
  fmt::print("bench sampler: through the background loader: {:.0f} samples/s\n", samples / r.loaded_s);
}

}  // namespace

void add_bench_tokens(CLI::App& bench, GlobalOptions& global) {
  auto d = std::make_shared<BenchTokenDbOptions>();
  CLI::App* tokendb = bench.add_subcommand(
      "tokendb", "writes a token database of random tokens, reads random clips: MB/s, samples/s, peak RSS");
  add_config_options(*tokendb, d->config, /*file_required=*/false);
  tokendb->add_option("--out", d->request.out, "where the database is written (removed afterwards unless --keep)")
      ->capture_default_str();
  tokendb->add_option("--tokens", d->tokens, "at least this many tokens (1e8, 100M)")->capture_default_str();
  tokendb->add_option("--samples", d->request.samples, "random clips read")
      ->check(positive_number())
      ->capture_default_str();
  tokendb->add_option("--shard-clips", d->request.shard_clips, "clips per shard")
      ->check(positive_number())
      ->capture_default_str();
  tokendb->add_flag("--keep", d->keep, "keep the database");
  tokendb->callback([&global, d] { run_tokendb(global, *d); });

  auto s = std::make_shared<BenchSamplerOptions>();
  CLI::App* sampler = bench.add_subcommand("sampler", "samples/s of token sampling + collation into batches");
  add_config_options(*sampler, s->config, /*file_required=*/false);
  sampler->add_option("--db", s->request.db, "a token database (its train split); default: random tokens in memory");
  sampler->add_option("--batch", s->request.batch, "samples per batch")
      ->check(positive_number())
      ->capture_default_str();
  sampler->add_option("--batches", s->request.batches, "timed batches")
      ->check(positive_number())
      ->capture_default_str();
  sampler->callback([&global, s] { run_sampler(global, *s); });
}

}  // namespace egom2p::app
