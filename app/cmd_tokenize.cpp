// `egom2p tokenize --config configs/tokenize/<name>.yaml`: clips -> token database (design.md §6);
// `egom2p tokenize --info DB` prints its coverage, `--verify DB` checks every file.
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
  std::string info, verify;
};

}  // namespace

void add_cmd_tokenize(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<TokenizeOptionsCli>();
  CLI::App* cmd = app.add_subcommand("tokenize", "clips -> token database through the trained tokenizers");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--info", o->info, "print a database's modalities, datasets and coverage instead");
  cmd->add_option("--verify", o->verify, "check every index and shard of a database instead");
  cmd->callback([&global, o] {
    apply_global_options(global);
    if (!o->info.empty()) return fmt::print("{}", token_database_info(o->info));
    if (!o->verify.empty()) return run_verify(o->verify);
    EGOM2P_CHECK(!o->config.file.empty(), UsageError, "tokenize: --config is required (or --info DB / --verify DB)");
    tokenize_clips(load_config(o->config.file, o->config.overrides), o->config.file);
  });
}

}  // namespace egom2p::app
