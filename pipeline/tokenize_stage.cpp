#include "pipeline/tokenize_stage.h"

#include "pipeline/tokenizer_setup.h"

#include "framework/config/config_visitor.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/token_store.h"
#include "framework/tokens/tokenize_run.h"
#include "framework/tokens/wds_shards.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

namespace egom2p::pipeline {
namespace {

/// `tokenize:` — which clips, through which trained tokenizers.
struct TokenizeConfig {
  std::string clips = "runs/clips";
  std::vector<std::string> tokenizers;  // tokenizer run folders or tokenizer config files
  std::vector<std::string> datasets;
  std::vector<std::string> splits{"train", "val"};
  int64_t batch_size = 16;
  int64_t shard_clips = 4096;
  int64_t workers = 0;
  void visit(ConfigVisitor& v) {
    v.key("clips", clips, "clip store root (egom2p curate's out)").non_empty();
    v.key("tokenizers", tokenizers,
          "one per modality: a tokenizer run folder (tokenizer train's out) or a tokenizer config file");
    v.key("datasets", datasets, "datasets of the clip store to tokenize; empty = all");
    v.key("splits", splits, "splits to tokenize").non_empty();
    v.key("batch_size", batch_size, "clips per encode call").positive();
    v.key("shard_clips", shard_clips, "clips per shard (the unit written and resumed)").in_range(1, 1 << 20);
    v.key("workers", workers, "clip-reading threads; 0 = runtime.threads").at_least(0);
  }
};

}  // namespace

EGOM2P_REGISTER_CONFIG_SECTION(TokenizeConfig, "tokenize", "egom2p tokenize: clips -> token database");

namespace {

/// The trained tokenizers `tokenize.tokenizers` lists, and what the manifest records of each.
struct LoadedTokenizers {
  std::vector<TrainedTokenizer> loaded;
  std::vector<TokenizerBinding> bindings;
  std::vector<TokenModalityInfo> infos() const {
    std::vector<TokenModalityInfo> out;
    for (const auto& b : bindings) out.push_back(b.info);
    return out;
  }
};

LoadedTokenizers load_tokenizers(const TokenizeConfig& cfg, const std::string& file, const c10::Device& device) {
  EGOM2P_CHECK(!cfg.tokenizers.empty(), UsageError,
               "{}: tokenize.tokenizers: empty; list the tokenizer run folders (or configs) to tokenize with", file);
  LoadedTokenizers out;
  for (const std::string& entry : cfg.tokenizers) {
    TrainedTokenizer t = load_trained_tokenizer(entry, device);
    for (const auto& b : out.bindings)
      EGOM2P_CHECK(b.info.name != t.modality->name(), UsageError,
                   "tokenize.tokenizers: two tokenizers for '{}' ({} and {})", b.info.name, b.info.tokenizer, entry);
    TokenizerBinding b;
    b.modality = t.modality;
    b.tokenizer = t.tokenizer.get();
    b.info.name = t.modality->name();
    b.info.layout = t.modality->layout();
    b.info.tokenizer = t.files.front();
    b.info.tokenizer_id = t.id;
    EGOM2P_CHECK(t.tokenizer->codebook_size() == b.info.layout.codebook_size, UsageError,
                 "{}: the tokenizer has {} codes, modality '{}' lays out {}", entry, t.tokenizer->codebook_size(),
                 b.info.name, b.info.layout.codebook_size);
    fmt::print("tokenize: {} via {} ({} tokens x {} codes)\n", b.info.name, b.info.tokenizer,
               b.info.layout.grid_string(), b.info.layout.codebook_size);
    out.bindings.push_back(std::move(b));
    out.loaded.push_back(std::move(t));
  }
  return out;
}

void print_wds_summary(const std::string& what, const WdsSummary& s, const std::string& where) {
  fmt::print("tokenize: {} {} samples in {} shard files; {}\n", what, s.samples, s.shards, where);
}

}  // namespace

void tokenize_clips(const Config& config, const std::string& file, bool official_shards) {
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  const auto& cfg = config.section<TokenizeConfig>("tokenize");
  const LoadedTokenizers tokenizers = load_tokenizers(cfg, file, rc.device);
  const std::vector<TokenizerBinding>& bindings = tokenizers.bindings;
  TokenizeOptions options;
  options.datasets = cfg.datasets;
  options.splits = cfg.splits;
  options.batch_size = cfg.batch_size;
  options.shard_clips = cfg.shard_clips;
  options.workers = cfg.workers > 0 ? cfg.workers : rc.num_threads;
  const TokenizeSummary s = tokenize_clip_store(cfg.clips, config.out, bindings, options);
  std::string tokens;
  for (size_t k = 0; k < bindings.size(); ++k)
    tokens += fmt::format("{}{} {}", k ? ", " : "", bindings[k].info.name, s.tokens[k]);
  fmt::print("tokenize: {} clips in {:.1f} s ({} chunks written, {} already complete); tokens: {}\n", s.clips,
             s.seconds, s.chunks_written, s.chunks_existing, tokens);
  std::string split;
  for (size_t k = 0; k < bindings.size(); ++k)
    split += fmt::format("{}{} {:.1f} + {:.1f}", k ? ", " : "", bindings[k].info.name, s.read_seconds[k],
                         s.encode_seconds[k]);
  fmt::print("tokenize: seconds reading clips + encoding, per modality: {}\n", split);
  fmt::print("tokenize: database in {}\n", config.out);
  if (official_shards) {
    const std::string root = (std::filesystem::path(config.out) / "wds").string();
    print_wds_summary("wrote", export_wds(config.out, root), "official shards in " + root);
  }
}

void export_token_shards(const std::string& db, const std::string& root, int64_t samples_per_shard) {
  print_wds_summary("wrote", export_wds(db, root, samples_per_shard), "official shards in " + root);
}

void import_token_shards(const std::vector<std::string>& sources, const std::string& db, const Config* config,
                         const std::string& file, const std::string& split) {
  WdsImportOptions options;
  options.split = split;
  LoadedTokenizers tokenizers;
  if (config) {
    const auto& cfg = config->section<TokenizeConfig>("tokenize");
    tokenizers = load_tokenizers(cfg, file, c10::Device(c10::kCPU));
    options.modalities = tokenizers.infos();
    options.shard_clips = cfg.shard_clips;
  }
  print_wds_summary("imported", import_wds(sources, db, options), "database in " + db);
}

/// The coverage table (the paper's Table 1): datasets x modalities, clips per split, tokens.
std::string token_database_info(const std::string& db) {
  std::string out;
  const TokenManifest m = read_token_manifest(manifest_path(db));
  out += fmt::format("token database {} (format {}, {}), from {}\n", db, m.version,
                     m.complete ? "complete" : "UNFINISHED", m.source);
  out += fmt::format("{:<10} {:>7} {:>9} {:>11}  {}\n", "modality", "codes", "grid", "tokens/clip", "tokenizer");
  for (const auto& t : m.modalities)
    out += fmt::format("{:<10} {:>7} {:>9} {:>11}  {} [{}]\n", t.name, t.layout.codebook_size, t.layout.grid_string(),
                       t.layout.num_tokens(), t.tokenizer, t.tokenizer_id);
  std::vector<std::string> splits;
  for (const auto& d : m.datasets)
    for (const auto& s : d.splits)
      if (std::find(splits.begin(), splits.end(), s.name) == splits.end()) splits.push_back(s.name);
  out += fmt::format("\n{:<18}", "dataset");
  for (const auto& s : splits) out += fmt::format(" {:>8}", s);
  for (const auto& t : m.modalities) out += fmt::format(" {:>8}", t.name);
  out += fmt::format(" {:>12}\n", "tokens");
  std::vector<int64_t> total_with(m.modalities.size(), 0), total_split(splits.size(), 0);
  int64_t total_tokens = 0;
  for (const auto& d : m.datasets) {
    out += fmt::format("{:<18}", d.name);
    std::vector<int64_t> with(m.modalities.size(), 0);
    int64_t clips = 0, tokens = 0;
    for (size_t j = 0; j < splits.size(); ++j) {
      const TokenSplitInfo* s = d.split(splits[j]);
      out += fmt::format(" {:>8}", s ? s->clips : 0);
      if (!s) continue;
      clips += s->clips;
      total_split[j] += s->clips;
      for (size_t k = 0; k < with.size(); ++k) with[k] += s->clips_with[k];
    }
    for (size_t k = 0; k < with.size(); ++k) {
      // "yes" when every clip has it, "-" when none does, else how many do.
      const std::string cell = with[k] == 0 ? "-" : with[k] == clips ? "yes" : std::to_string(with[k]);
      out += fmt::format(" {:>8}", cell);
      tokens += with[k] * m.modalities[k].layout.num_tokens();
      total_with[k] += with[k];
    }
    total_tokens += tokens;
    out += fmt::format(" {:>12}\n", tokens);
  }
  out += fmt::format("{:<18}", "total");
  for (int64_t n : total_split) out += fmt::format(" {:>8}", n);
  for (int64_t n : total_with) out += fmt::format(" {:>8}", n);
  out += fmt::format(" {:>12}\n", total_tokens);
  return out;
}

}  // namespace egom2p::pipeline
