#include "framework/io/folder_lock.h"

#include "framework/runtime/error.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace egom2p {
namespace fs = std::filesystem;

FolderLock::FolderLock(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  EGOM2P_CHECK(!ec, IoError, "{}: cannot create the output folder: {}", dir.string(), ec.message());
  const fs::path path = dir / ".egom2p.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  EGOM2P_CHECK(fd_ >= 0, IoError, "{}: cannot open {}: {}", dir.string(), path.filename().string(),
               std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char holder[32] = {};
    [[maybe_unused]] const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    EGOM2P_CHECK(err != EWOULDBLOCK, IoError,
                 "{}: another process (pid {}) is writing this folder; {} needs it to itself (wait for that run, or "
                 "write elsewhere with --set out=...)",
                 dir.string(), holder[0] ? holder : "?", what);
    throw IoError(fmt::format("{}: cannot lock {}: {}", dir.string(), path.filename().string(), std::strerror(err)));
  }
  const std::string pid = std::to_string(::getpid());
  // The pid is only for the message above: a failure to record it changes nothing.
  [[maybe_unused]] const bool recorded = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) > 0;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace egom2p
