#pragma once
// A token database shard: one chunk's uint16 token rows of one modality, memory-mapped.

#include <cstdint>
#include <memory>
#include <string>

namespace egom2p {

class MappedFile;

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

}  // namespace egom2p
