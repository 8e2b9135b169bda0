#pragma once
// `egom2p tokenize` (design.md §6): the `tokenize:` section, every clip of a clip store through
// the trained tokenizer of each modality it lists into a token database, and the database's
// coverage table (the paper's Table 1).

#include "framework/config/config.h"

#include <string>

namespace egom2p::pipeline {

/// Tokenizes `config`'s clips into its `out` (resuming a database begun with the same
/// tokenizers); progress and the summary on stdout. `file` names the config in errors.
void tokenize_clips(const Config& config, const std::string& file);

/// The coverage table of the database at `db`: its modalities, then datasets x splits and
/// modalities, with token counts.
std::string token_database_info(const std::string& db);

}  // namespace egom2p::pipeline
