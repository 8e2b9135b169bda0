#pragma once
// The token database (design.md §6): what `egom2p tokenize` writes and pretraining reads.
//
//   <db>/manifest.yaml                          format version, the tokenizers (codebook, grid,
//                                               checkpoint and its checksum), datasets, splits,
//                                               clip counts; `complete: true` once finished
//   <db>/<dataset>/<split>/index-00000.bin      the clips of chunk 0: id -> row of each modality
//   <db>/<dataset>/<split>/<modality>-00000.u16 chunk 0's tokens of one modality, uint16 rows
//
// A chunk holds up to `shard_clips` clips (sorted ids), so the database streams: nothing is ever
// all in memory, a chunk is the unit of resumption (its index is written last, so an index on
// disk means the chunk is whole), and reads memory-map the shards. Every file is written under a
// temporary name and renamed. Index and shard headers carry magic, version and a CRC-32C of
// their body: an index is checked when opened, a shard on its first use and by verify.
//
// This file: the manifest, what a database holds.

#include "framework/modality/modality.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

/// Version of the manifest, index and shard formats this build writes and reads.
inline constexpr int64_t kTokenFormatVersion = 1;

/// One tokenized modality as the manifest records it.
struct TokenModalityInfo {
  std::string name;
  TokenLayout layout;        // grid and codebook size
  std::string tokenizer;     // the weights (or TorchScript pair) it was tokenized with
  std::string tokenizer_id;  // "crc32c:<hex>" of those files and the tokenizer's config
};

/// The names of `mods`, in their order.
std::vector<std::string> modality_names(const std::vector<TokenModalityInfo>& mods);

struct TokenSplitInfo {
  std::string name;
  int64_t clips = 0;
  int64_t chunks = 0;
  std::vector<int64_t> clips_with;  // per modality (manifest order): clips that have it
};

struct TokenDatasetInfo {
  std::string name;
  std::vector<TokenSplitInfo> splits;
  const TokenSplitInfo* split(const std::string& name) const;  // null when absent
};

struct TokenManifest {
  int64_t version = kTokenFormatVersion;
  bool complete = false;
  int64_t shard_clips = 4096;
  std::string source;  // the clip store it was made from (informational)
  std::vector<TokenModalityInfo> modalities;
  std::vector<TokenDatasetInfo> datasets;
  /// Index of a modality in `modalities`, -1 when absent.
  int64_t modality_index(const std::string& name) const;
  /// The modalities' names in manifest order (the order of every per-modality vector).
  std::vector<std::string> modality_names() const;
};

/// `<db>/manifest.yaml`; DataError naming the file and key on a malformed or other-version one.
std::string manifest_path(const std::string& db);
TokenManifest read_token_manifest(const std::string& path);
std::string format_token_manifest(const TokenManifest& manifest);

}  // namespace egom2p
