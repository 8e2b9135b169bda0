#pragma once
// A token database chunk's index: which clips, and each one's row in each modality's shard
// (framework/tokens/token_manifest.h has the layout of the database).

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

/// File names of chunk `chunk` of a split.
std::string token_index_path(const std::string& db, const std::string& dataset, const std::string& split,
                             int64_t chunk);
std::string token_shard_path(const std::string& db, const std::string& dataset, const std::string& split,
                             const std::string& modality, int64_t chunk);

/// One chunk's clips: ids and, per clip and modality (manifest order), its row in the modality's
/// shard, or -1 when the clip lacks the modality.
struct TokenChunkIndex {
  std::vector<std::string> ids;
  std::vector<std::vector<int32_t>> rows;  // [clip][modality]
  /// Rows of each modality's shard (clips that have it).
  std::vector<int64_t> shard_rows(int64_t num_modalities) const;
};

/// Writes / reads (and checks: magic, version, size, CRC) a chunk index; errors name the file.
void write_token_index(const std::string& path, const TokenChunkIndex& index, int64_t num_modalities);
TokenChunkIndex read_token_index(const std::string& path, int64_t num_modalities);

}  // namespace egom2p
