#pragma once
// One writer per output folder: `<dir>/.egom2p.lock`, held with flock(2) while a command writes
// the folder. The kernel releases it when the process ends, SIGKILL included, so a killed run
// never leaves a stale lock; a second process that asks for a held folder is refused.

#include <filesystem>
#include <string>

namespace egom2p {

class FolderLock {
 public:
  /// Creates `dir` when missing and takes its lock; IoError naming the folder, `what` (the
  /// command) and the holder's pid when another process writes it.
  FolderLock(const std::filesystem::path& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace egom2p
