#pragma once
// A read-only memory mapping of a whole file (POSIX mmap), for the token database: pages are
// read on demand, so a 4B-token database is never in memory, and random sample reads touch only
// the pages they need (MADV_RANDOM: no read-ahead of neighbours nobody asked for).

#include <cstddef>
#include <cstdint>
#include <string>

namespace egom2p {

class MappedFile {
 public:
  /// IoError naming the file when it cannot be opened or mapped.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const std::string& path() const { return path_; }
  const unsigned char* data() const { return data_; }
  size_t size() const { return size_; }
  /// Drops the mapped pages from this process's resident set (MADV_DONTNEED; the data stays in
  /// the page cache and the next access faults it back in), so random reads over a database far
  /// larger than memory do not accumulate in RSS. Safe while other threads read.
  void release() const;

 private:
  std::string path_;
  const unsigned char* data_ = nullptr;
  size_t size_ = 0;
};

/// Asks the kernel to drop a (written, synced) file from the page cache, so the next read of it
/// comes from disk: what a benchmark of cold reads needs. Best effort.
void evict_from_page_cache(const std::string& path);

/// CRC-32C of bytes [offset, offset + n) of a file (continuing from `crc`, as crc32c does), read
/// in blocks with pread (not through a mapping, so checking a large shard does not grow the
/// process's resident set). DataError when the file is shorter.
uint32_t file_crc32c(const std::string& path, uint64_t offset, uint64_t n, uint32_t crc = 0);

}  // namespace egom2p
