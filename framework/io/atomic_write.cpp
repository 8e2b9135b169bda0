#include "framework/io/atomic_write.h"

#include "framework/runtime/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace egom2p {
namespace fs = std::filesystem;
namespace {

void fsync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;  // best effort: some file systems refuse O_DIRECTORY opens
  ::fsync(fd);
  ::close(fd);
}

fs::path parent_or_dot(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

void ensure_parent(const fs::path& path) {
  std::error_code ec;
  fs::create_directories(parent_or_dot(path), ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", parent_or_dot(path).string(), ec.message()));
}

}  // namespace

fs::path temporary_sibling(const fs::path& path) {
  static std::atomic<int> counter{0};
  const fs::path name = path.filename();
  return parent_or_dot(path) / fmt::format(".{}.tmp-{}-{}", name.string(), ::getpid(), counter.fetch_add(1));
}

void write_file_atomic(const fs::path& path, std::string_view data) {
  AtomicFile file(path);
  file.stream().write(data.data(), static_cast<std::streamsize>(data.size()));
  file.commit();
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  ensure_parent(path_);
  temp_ = temporary_sibling(path_);
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError(fmt::format("{}: cannot create: {}", temp_.string(), std::strerror(errno)));
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw IoError(fmt::format("{}: write failed (disk full?)", path_.string()));
  fsync_path(temp_, false);
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot rename into place: {}", path_.string(), ec.message()));
  fsync_path(parent_or_dot(path_), true);
  committed_ = true;
}

AtomicDir::AtomicDir(fs::path path) : path_(std::move(path)) {
  ensure_parent(path_);
  temp_ = temporary_sibling(path_);
  std::error_code ec;
  fs::create_directory(temp_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder: {}", temp_.string(), ec.message()));
}

AtomicDir::~AtomicDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void AtomicDir::commit() {
  std::error_code ec;
  // rename() cannot replace a non-empty folder: move the old one aside first, drop it after.
  fs::path old;
  if (fs::exists(path_, ec)) {
    old = temporary_sibling(path_);
    fs::rename(path_, old, ec);
    if (ec) throw IoError(fmt::format("{}: cannot move the old folder aside: {}", path_.string(), ec.message()));
  }
  fs::rename(temp_, path_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, path_, ec);
    throw IoError(fmt::format("{}: cannot rename into place", path_.string()));
  }
  fsync_path(parent_or_dot(path_), true);
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace egom2p
