#pragma once
// Writes a token database chunk by chunk, resumably (`egom2p tokenize`).

#include "framework/tokens/token_index.h"
#include "framework/tokens/token_manifest.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

/// Builds a database chunk by chunk. An existing database is continued only when its manifest
/// names the same modalities and tokenizers (else DataError naming the manifest), so a restart
/// after a kill redoes only the chunks that were not finished.
class TokenDatabaseWriter {
 public:
  TokenDatabaseWriter(std::string db, std::vector<TokenModalityInfo> modalities, int64_t shard_clips,
                      std::string source);

  const std::vector<TokenModalityInfo>& modalities() const { return manifest_.modalities; }
  /// What manifest.yaml says (complete after finish()).
  const TokenManifest& manifest() const { return manifest_; }
  int64_t shard_clips() const { return manifest_.shard_clips; }

  /// Whether the chunk is on disk, whole, with exactly these clip ids (its counts are then recorded).
  bool has_chunk(const std::string& dataset, const std::string& split, int64_t chunk,
                 const std::vector<std::string>& ids);
  /// tokens[m]: the rows of modality m (codes, uint16) of the clips that have it, in clip order,
  /// index.rows[c][m] numbering them.
  void write_chunk(const std::string& dataset, const std::string& split, int64_t chunk, const TokenChunkIndex& index,
                   const std::vector<std::vector<uint16_t>>& tokens);
  /// Records a split as finished with `chunks` chunks (removing stale chunks past them) and, on
  /// finish(), writes the complete manifest.
  void end_split(const std::string& dataset, const std::string& split, int64_t chunks);
  void finish();

 private:
  void record(const std::string& dataset, const std::string& split, const TokenChunkIndex& index);
  TokenSplitInfo& split_info(const std::string& dataset, const std::string& split);

  std::string db_;
  TokenManifest manifest_;
};

}  // namespace egom2p
