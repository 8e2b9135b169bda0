#pragma once
// Tar archives as WebDataset shards hold them (POSIX ustar, as Python's tarfile writes them):
// read by mapping the file and listing its regular members (pax `path` records and GNU long
// names honoured; folders, links and other special members skipped, as WebDataset does); every
// header's checksum and every member's extent are checked, so a damaged or truncated shard is a
// DataError naming the file and the member. Written as ustar, members in the order added, owner
// 0 and time 0 (the same tokens give the same bytes), atomically.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace egom2p {

class AtomicFile;
class MappedFile;

struct TarMember {
  std::string name;
  uint64_t offset = 0;  // of its data in the file
  uint64_t size = 0;
};

class TarReader {
 public:
  /// IoError when the file cannot be read; DataError when it is not a whole tar archive.
  explicit TarReader(const std::string& path);
  ~TarReader();
  const std::string& path() const { return path_; }
  const std::vector<TarMember>& members() const { return members_; }
  /// A member's bytes, shared so an in-memory reader (an .npz) can keep them.
  std::shared_ptr<const std::string> read(const TarMember& member) const;

 private:
  std::string path_;
  std::unique_ptr<MappedFile> file_;
  std::vector<TarMember> members_;
};

/// Members streamed to a temporary file that becomes `path` on commit().
class TarWriter {
 public:
  explicit TarWriter(const std::string& path);
  ~TarWriter();
  /// IoError for a name ustar cannot hold (over 255 bytes, or no '/' to split one over 100).
  void add(const std::string& name, std::string_view data);
  void commit();

 private:
  std::string path_;
  std::unique_ptr<AtomicFile> file_;
};

}  // namespace egom2p
