#pragma once
// `egom2p tokenize` (design.md §6): the `tokenize:` section, every clip of a clip store through
// the trained tokenizer of each modality it lists into a token database, and the database's
// coverage table (the paper's Table 1).

#include "framework/config/config.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::pipeline {

/// Tokenizes `config`'s clips into its `out` (resuming a database begun with the same
/// tokenizers); progress and the summary on stdout. `file` names the config in errors. With
/// `official_shards`, the database is then also written as the official WebDataset shards in
/// `<out>/wds` (framework/tokens/wds_shards.h).
void tokenize_clips(const Config& config, const std::string& file, bool official_shards = false);

/// A finished database as official shards under `root`.
void export_token_shards(const std::string& db, const std::string& root, int64_t samples_per_shard);

/// Official shards (an export, or folders and data_path patterns: wds_shards.h) into a database
/// at `db`. Shards egom2p wrote carry their tokenizers; others take them from `config`'s
/// `tokenize.tokenizers` (then the sources are one split, named `split`).
void import_token_shards(const std::vector<std::string>& sources, const std::string& db, const Config* config,
                         const std::string& file, const std::string& split);

/// The coverage table of the database at `db`: its modalities, then datasets x splits and
/// modalities, with token counts.
std::string token_database_info(const std::string& db);

}  // namespace egom2p::pipeline
