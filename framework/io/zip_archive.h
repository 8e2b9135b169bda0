#pragma once
// Zip archives as PyTorch (torch.save, TorchScript) and NumPy (.npz) write them: entries stored or
// deflated, zip64 sizes and offsets. Reading checks every offset against the file, so a truncated
// or corrupted archive is a DataError naming the file and the entry, never a crash. Writing stores
// entries uncompressed, data aligned to 64 bytes as torch.save does, atomically.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace egom2p {

struct ZipEntry {
  std::string name;
  uint16_t method = 0;  // 0 stored, 8 deflate
  uint64_t compressed_size = 0, size = 0;
  uint64_t local_header = 0;  // offset of its local file header
  uint32_t crc32 = 0;
};

class ZipReader {
 public:
  /// IoError when the file cannot be read; DataError when it is not a zip archive.
  explicit ZipReader(const std::string& path);
  /// An archive held in memory (a member of a tar shard); `name` is what errors call it.
  ZipReader(std::string name, std::shared_ptr<const std::string> bytes);
  ~ZipReader();
  const std::string& path() const { return path_; }
  const std::vector<ZipEntry>& entries() const { return entries_; }
  /// The entry of that name, or null.
  const ZipEntry* find(std::string_view name) const;
  /// Its bytes (inflated, CRC checked). DataError naming the archive and the entry.
  std::string read(const ZipEntry& entry) const;
  std::string read(std::string_view name) const;
  /// Its `entry.size` bytes written to `out` (no intermediate copy: a stored tensor's storage is
  /// read straight into the tensor). Checked as read(); call check_size() before allocating `out`.
  void read_into(const ZipEntry& entry, void* out) const;
  /// DataError unless the entry's size can be true of this file: its compressed bytes fit in it,
  /// a stored entry is its own size, a deflated one at most 1032 times it (deflate's largest
  /// ratio). A corrupt size field then costs an error, not gigabytes of buffer.
  void check_size(const ZipEntry& entry) const;

 private:
  void read_central_directory();
  std::string path_;
  std::shared_ptr<const void> owner_;  // keeps the mapping or the bytes alive
  const unsigned char* data_ = nullptr;
  size_t size_ = 0;
  std::vector<ZipEntry> entries_;
};

/// Whether the file starts like a zip archive ("PK\3\4").
bool looks_like_zip(const std::string& path);

/// Collects entries, then writes the archive to a temporary name and renames it.
class ZipWriter {
 public:
  void add(std::string name, std::string data);
  /// IoError naming `path` on failure (then `path` is untouched).
  void write(const std::string& path) const;
  /// The archive's bytes (`name` for errors), as write() would put them in a file.
  std::string bytes(const std::string& name) const;

 private:
  void emit(std::ostream& out, const std::string& path) const;
  std::vector<std::pair<std::string, std::string>> entries_;
};

}  // namespace egom2p
