// `egom2p tokenize --config configs/tokenize/<name>.yaml`: clips -> token database (design.md §6);
// `egom2p tokenize --info DB` prints its coverage, `--verify DB` checks every file; `--format wds`,
// `--export-wds DB` and `--import ROOT` write and read the official WebDataset token shards.
#include "app/cli_common.h"
#include "pipeline/tokenize_stage.h"

#include "framework/config/config.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_store.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

void run_verify(const std::string& db) {
  const TokenVerifyReport r = verify_token_database(db);
  fmt::print("tokenize --verify: {} OK: {} index files, {} shards, {:.1f} MB checked\n", db, r.indexes, r.shards,
             static_cast<double>(r.bytes) / 1e6);
}

struct TokenizeOptionsCli {
  ConfigOptions config;
  std::string info, verify, format = "db", export_wds, out, split = "train";
  std::vector<std::string> import_wds;
  int64_t samples_per_shard = 1000;
};

void run_shards(const TokenizeOptionsCli& o) {
  EGOM2P_CHECK(!o.out.empty(), UsageError, "tokenize: --export-wds and --import need --out");
  if (!o.export_wds.empty()) return pipeline::export_token_shards(o.export_wds, o.out, o.samples_per_shard);
  if (o.config.file.empty()) return pipeline::import_token_shards(o.import_wds, o.out, nullptr, "", o.split);
  const Config config = load_config(o.config.file, o.config.overrides);
  pipeline::import_token_shards(o.import_wds, o.out, &config, o.config.file, o.split);
}

}  // namespace

void add_cmd_tokenize(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<TokenizeOptionsCli>();
  CLI::App* cmd = app.add_subcommand("tokenize", "clips -> token database through the trained tokenizers");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--info", o->info, "print a database's modalities, datasets and coverage instead");
  cmd->add_option("--verify", o->verify, "check every index and shard of a database instead");
  cmd->add_option("--format", o->format, "db: the token database; wds: also the official shards in <out>/wds")
      ->check(CLI::IsMember({"db", "wds"}));
  cmd->add_option("--export-wds", o->export_wds, "write a finished database as official shards in --out instead");
  cmd->add_option("--import", o->import_wds,
                  "official shards into a database at --out: an --export-wds output, or folders of "
                  "<modality>/<dataset>/*.tar and mixture data_path patterns (<root>/[rgb,cam]/<dataset>/"
                  "shard-{000000..000040}.tar), which need --config for the tokenizers");
  cmd->add_option("--out", o->out, "--export-wds: the shard root; --import: the database");
  cmd->add_option("--split", o->split, "--import of official shards: the split they are");
  cmd->add_option("--samples-per-shard", o->samples_per_shard, "--export-wds: samples per tar (the official 1000)")
      ->check(CLI::PositiveNumber);
  cmd->callback([&global, o] {
    apply_global_options(global);
    if (!o->info.empty()) return fmt::print("{}", token_database_info(o->info));
    if (!o->verify.empty()) return run_verify(o->verify);
    EGOM2P_CHECK(o->export_wds.empty() || o->import_wds.empty(), UsageError,
                 "tokenize: --export-wds and --import are two commands; give one");
    if (!o->export_wds.empty() || !o->import_wds.empty()) return run_shards(*o);
    EGOM2P_CHECK(!o->config.file.empty(), UsageError, "tokenize: --config is required (or --info DB / --verify DB)");
    tokenize_clips(load_config(o->config.file, o->config.overrides), o->config.file, o->format == "wds");
  });
}

}  // namespace egom2p::app
