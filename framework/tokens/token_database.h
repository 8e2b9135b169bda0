#pragma once
// A finished token database opened for reading: what pretraining samples from, and its verification.

#include "framework/tokens/token_corpus.h"
#include "framework/tokens/token_manifest.h"
#include "framework/tokens/token_shard.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace egom2p {

/// A finished database opened for reading one split: the TokenSource of pretraining. Indexes
/// are read (and checked) on open; shards are mapped and checked on first use. Thread-safe.
class TokenDatabase final : public TokenCorpus {
 public:
  TokenDatabase(const std::string& db, const std::string& split);
  ~TokenDatabase() override;

  const TokenManifest& manifest() const override { return manifest_; }
  const std::string& split() const { return split_; }
  std::vector<int64_t> dataset_sizes() const override;
  std::vector<at::Tensor> tokens(int64_t dataset, int64_t clip) const override;
  const std::string& clip_id(int64_t dataset, int64_t clip) const override;
  std::string where() const override;
  const char* holds() const override { return "the database has"; }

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
  mutable int64_t reads_ = 0;                       // guarded by mutex_
  mutable std::vector<const TokenShard*> touched_;  // guarded by mutex_
};

/// What verify_token_database checked.
struct TokenVerifyReport {
  int64_t indexes = 0, shards = 0, bytes = 0;
};
/// Reads every index and shard of every split in full; DataError naming the first bad file.
TokenVerifyReport verify_token_database(const std::string& db);

}  // namespace egom2p
