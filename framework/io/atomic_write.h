#pragma once
// Nothing half-written (design.md §12): outputs go to a temporary name in the same folder, are
// flushed to disk, then renamed over the target; an abandoned temporary is removed.

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace egom2p {

/// Writes `data` to `path` atomically. IoError on failure (the target is left untouched).
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

/// A file written through stream() that appears at `path` only on commit().
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  // removes the temporary when not committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// A folder filled under a temporary name and renamed to `path` on commit(), replacing an
/// existing folder of that name (a clip, a checkpoint).
class AtomicDir {
 public:
  explicit AtomicDir(std::filesystem::path path);
  ~AtomicDir();  // removes the temporary folder when not committed
  AtomicDir(const AtomicDir&) = delete;
  AtomicDir& operator=(const AtomicDir&) = delete;

  /// The folder to write into.
  const std::filesystem::path& temp_path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// A unique sibling name "<name>.tmp-<pid>-<n>" for temporaries.
std::filesystem::path temporary_sibling(const std::filesystem::path& path);

}  // namespace egom2p
