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

#include "framework/modality.h"
#include "framework/sample_stream.h"

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace egom2p {

class MappedFile;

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

/// File names of chunk `chunk` of a split.
std::string token_index_path(const std::string& db, const std::string& dataset, const std::string& split, int64_t chunk);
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

/// Writes a shard atomically: `rows` x `tokens_per_row` codes, each < codebook_size.
void write_token_shard(const std::string& path, const uint16_t* tokens, int64_t rows, int64_t tokens_per_row,
                       int64_t codebook_size);

/// A memory-mapped shard; the header is checked on open against what the manifest says.
class TokenShard {
 public:
  TokenShard(const std::string& path, int64_t tokens_per_row, int64_t codebook_size);
  ~TokenShard();
  int64_t rows() const { return rows_; }
  const uint16_t* row(int64_t r) const;
  /// See MappedFile::release.
  void release() const;
  /// Recomputes the payload CRC (read with pread, not through the mapping); DataError on mismatch.
  void verify() const;

 private:
  std::unique_ptr<MappedFile> file_;
  int64_t rows_ = 0, tokens_per_row_ = 0;
  uint32_t crc_ = 0;
};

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

/// A finished database opened for reading one split: the TokenSource of pretraining. Indexes
/// are read (and checked) on open; shards are mapped and checked on first use. Thread-safe.
class TokenDatabase final : public TokenSource {
 public:
  TokenDatabase(const std::string& db, const std::string& split);
  ~TokenDatabase() override;

  const TokenManifest& manifest() const { return manifest_; }
  const std::string& split() const { return split_; }
  int64_t num_modalities() const override { return static_cast<int64_t>(manifest_.modalities.size()); }
  std::vector<int64_t> dataset_sizes() const override;
  std::vector<at::Tensor> tokens(int64_t dataset, int64_t clip) const override;
  const std::string& clip_id(int64_t dataset, int64_t clip) const;

  /// DataError naming the manifest unless it has modality `name` with this codebook and grid
  /// (a model refuses a database made for another configuration).
  void require(const std::string& name, const TokenLayout& layout) const;

 private:
  struct ClipRef {
    int32_t chunk;
    std::vector<int32_t> rows;
  };
  struct DatasetPart {
    std::vector<std::string> ids;
    std::vector<ClipRef> clips;
    std::vector<std::vector<std::unique_ptr<TokenShard>>> shards;  // [chunk][modality], opened lazily
  };
  const TokenShard& shard(int64_t dataset, int32_t chunk, int64_t modality) const;
  /// Every kReleaseEvery reads, the pages of the shards read since leave the resident set. The
  /// kernel maps up to 64 KiB around each faulting page (fault-around), so without this random
  /// reads would keep ~64 KiB per sample resident.
  void count_read(const std::vector<const TokenShard*>& read) const;
  static constexpr int64_t kReleaseEvery = 64;

  std::string db_, split_;
  TokenManifest manifest_;
  mutable std::vector<DatasetPart> parts_;
  mutable std::mutex mutex_;
  mutable int64_t reads_ = 0;                          // guarded by mutex_
  mutable std::vector<const TokenShard*> touched_;     // guarded by mutex_
};

/// What verify_token_database checked.
struct TokenVerifyReport {
  int64_t indexes = 0, shards = 0, bytes = 0;
};
/// Reads every index and shard of every split in full; DataError naming the first bad file.
TokenVerifyReport verify_token_database(const std::string& db);

}  // namespace egom2p
