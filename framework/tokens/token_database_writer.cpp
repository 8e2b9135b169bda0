#include "framework/tokens/token_database_writer.h"
#include "framework/tokens/token_store.h"

#include "framework/config/yaml_file_parser.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_format.h"
#include "framework/util/crc32c.h"
#include "framework/util/text_util.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;
using namespace token_format;

// ---------------------------------------------------------------------------------------------
// Writer

namespace {
bool same_tokenizers(const std::vector<TokenModalityInfo>& a, const std::vector<TokenModalityInfo>& b,
                     std::string& why) {
  if (a.size() != b.size()) {
    why = fmt::format("{} modalities, the config gives {}", a.size(), b.size());
    return false;
  }
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].layout.codebook_size != b[i].layout.codebook_size ||
        a[i].layout.grid != b[i].layout.grid || a[i].tokenizer_id != b[i].tokenizer_id) {
      why = fmt::format(
          "modality {} was tokenized as '{}' ({} codes, grid {}, tokenizer {} [{}]); the config gives "
          "'{}' ({} codes, grid {}, tokenizer {} [{}])",
          i, a[i].name, a[i].layout.codebook_size, a[i].layout.grid_string(), a[i].tokenizer, a[i].tokenizer_id,
          b[i].name, b[i].layout.codebook_size, b[i].layout.grid_string(), b[i].tokenizer, b[i].tokenizer_id);
      return false;
    }
  }
  return true;
}
}  // namespace

TokenDatabaseWriter::TokenDatabaseWriter(std::string db, std::vector<TokenModalityInfo> modalities, int64_t shard_clips,
                                         std::string source)
    : db_(std::move(db)) {
  TORCH_CHECK(shard_clips >= 1, "shard_clips >= 1");
  for (const auto& m : modalities)
    EGOM2P_CHECK(m.layout.codebook_size >= 1 && m.layout.codebook_size <= 65536, UsageError,
                 "modality {}: {} codes do not fit the database's uint16 tokens", m.name, m.layout.codebook_size);
  const std::string mpath = manifest_path(db_);
  if (fs::exists(mpath)) {  // continue it, but only with the same tokenizers
    const TokenManifest old = read_token_manifest(mpath);
    std::string why;
    EGOM2P_CHECK(same_tokenizers(old.modalities, modalities, why), DataError,
                 "{}: the database was made with other tokenizers: {}. Write to another folder, or delete this one",
                 mpath, why);
    EGOM2P_CHECK(old.shard_clips == shard_clips, DataError,
                 "{}: the database has {} clips per shard, the config asks for {}", mpath, old.shard_clips,
                 shard_clips);
  }
  manifest_.shard_clips = shard_clips;
  manifest_.source = std::move(source);
  manifest_.modalities = std::move(modalities);
  manifest_.complete = false;
  fs::create_directories(db_);
  write_file_atomic(mpath, format_token_manifest(manifest_));  // a reader refuses it until finish()
}

TokenSplitInfo& TokenDatabaseWriter::split_info(const std::string& dataset, const std::string& split) {
  auto d = std::find_if(manifest_.datasets.begin(), manifest_.datasets.end(),
                        [&](const TokenDatasetInfo& x) { return x.name == dataset; });
  if (d == manifest_.datasets.end()) d = manifest_.datasets.insert(d, TokenDatasetInfo{dataset, {}});
  for (auto& s : d->splits)
    if (s.name == split) return s;
  d->splits.push_back(TokenSplitInfo{split, 0, 0, std::vector<int64_t>(manifest_.modalities.size(), 0)});
  return d->splits.back();
}

void TokenDatabaseWriter::record(const std::string& dataset, const std::string& split, const TokenChunkIndex& index) {
  TokenSplitInfo& s = split_info(dataset, split);
  s.clips += static_cast<int64_t>(index.ids.size());
  const auto n = index.shard_rows(static_cast<int64_t>(manifest_.modalities.size()));
  for (size_t m = 0; m < n.size(); ++m) s.clips_with[m] += n[m];
}

bool TokenDatabaseWriter::has_chunk(const std::string& dataset, const std::string& split, int64_t chunk,
                                    const std::vector<std::string>& ids) {
  const std::string path = token_index_path(db_, dataset, split, chunk);
  if (!fs::exists(path)) return false;
  const auto num_mod = static_cast<int64_t>(manifest_.modalities.size());
  TokenChunkIndex index;
  try {
    index = read_token_index(path, num_mod);
  } catch (const DataError&) {
    return false;  // damaged: redone
  }
  if (index.ids != ids) return false;  // the clips changed since
  const auto rows = index.shard_rows(num_mod);
  for (int64_t m = 0; m < num_mod; ++m) {
    if (rows[static_cast<size_t>(m)] == 0) continue;
    const auto& info = manifest_.modalities[static_cast<size_t>(m)];
    try {
      const TokenShard shard(token_shard_path(db_, dataset, split, info.name, chunk), info.layout.num_tokens(),
                             info.layout.codebook_size);
      if (shard.rows() != rows[static_cast<size_t>(m)]) return false;
    } catch (const Error&) {
      return false;
    }
  }
  record(dataset, split, index);
  return true;
}

void TokenDatabaseWriter::write_chunk(const std::string& dataset, const std::string& split, int64_t chunk,
                                      const TokenChunkIndex& index, const std::vector<std::vector<uint16_t>>& tokens) {
  const auto num_mod = static_cast<int64_t>(manifest_.modalities.size());
  TORCH_CHECK(static_cast<int64_t>(tokens.size()) == num_mod, "write_chunk: one token list per modality");
  TORCH_CHECK(static_cast<int64_t>(index.ids.size()) <= manifest_.shard_clips, "write_chunk: chunk too large");
  const auto rows = index.shard_rows(num_mod);
  for (int64_t m = 0; m < num_mod; ++m) {
    const auto& info = manifest_.modalities[static_cast<size_t>(m)];
    const auto& t = tokens[static_cast<size_t>(m)];
    TORCH_CHECK(static_cast<int64_t>(t.size()) == rows[static_cast<size_t>(m)] * info.layout.num_tokens(),
                "write_chunk: ", info.name, " has ", t.size(), " tokens for ", rows[static_cast<size_t>(m)], " rows");
    const std::string path = token_shard_path(db_, dataset, split, info.name, chunk);
    if (rows[static_cast<size_t>(m)] == 0) {
      fs::remove(path);  // a stale shard of an earlier run
      continue;
    }
    write_token_shard(path, t.data(), rows[static_cast<size_t>(m)], info.layout.num_tokens(),
                      info.layout.codebook_size);
  }
  write_token_index(token_index_path(db_, dataset, split, chunk), index, num_mod);  // last: marks the chunk whole
  record(dataset, split, index);
}

void TokenDatabaseWriter::end_split(const std::string& dataset, const std::string& split, int64_t chunks) {
  split_info(dataset, split).chunks = chunks;
  // Chunks past the end (the split had more clips in an earlier run) would otherwise linger.
  for (int64_t c = chunks;; ++c) {
    const std::string index = token_index_path(db_, dataset, split, c);
    if (!fs::exists(index)) break;
    fs::remove(index);
    for (const auto& m : manifest_.modalities) fs::remove(token_shard_path(db_, dataset, split, m.name, c));
  }
}

void TokenDatabaseWriter::finish() {
  manifest_.complete = true;
  write_file_atomic(manifest_path(db_), format_token_manifest(manifest_));
}

}  // namespace egom2p
