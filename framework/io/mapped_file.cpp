#include "framework/io/mapped_file.h"

#include "framework/runtime/error.h"
#include "framework/util/crc32c.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace egom2p {
namespace {

/// Closes a descriptor at scope exit.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

int open_read(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  EGOM2P_CHECK(fd >= 0, IoError, "{}: cannot open: {}", path, std::strerror(errno));
  return fd;
}

}  // namespace

MappedFile::MappedFile(const std::string& path) : path_(path) {
  Fd f{open_read(path)};
  struct stat st {};
  EGOM2P_CHECK(::fstat(f.fd, &st) == 0, IoError, "{}: cannot stat: {}", path, std::strerror(errno));
  EGOM2P_CHECK(!S_ISDIR(st.st_mode), DataError, "{}: a folder, expected a file", path);
  size_ = static_cast<size_t>(st.st_size);
  if (size_ == 0) return;  // mmap of 0 bytes fails; an empty mapping is valid
  void* p = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, f.fd, 0);
  EGOM2P_CHECK(p != MAP_FAILED, IoError, "{}: cannot map {} bytes: {}", path, size_, std::strerror(errno));
  ::madvise(p, size_, MADV_RANDOM);
  data_ = static_cast<const unsigned char*>(p);
}

void MappedFile::release() const {
  if (data_) ::madvise(const_cast<unsigned char*>(data_), size_, MADV_DONTNEED);
}

MappedFile::~MappedFile() {
  if (data_) ::munmap(const_cast<unsigned char*>(data_), size_);
}

void evict_from_page_cache(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  Fd f{fd};
  ::posix_fadvise(f.fd, 0, 0, POSIX_FADV_DONTNEED);
}

uint32_t file_crc32c(const std::string& path, uint64_t offset, uint64_t n, uint32_t crc) {
  Fd f{open_read(path)};
  // Sequential read-ahead helps this pass; the pages stay in the page cache, not in our RSS.
  ::posix_fadvise(f.fd, static_cast<off_t>(offset), static_cast<off_t>(n), POSIX_FADV_SEQUENTIAL);
  std::vector<unsigned char> block(1 << 20);
  uint64_t done = 0;
  while (done < n) {
    const size_t want = static_cast<size_t>(std::min<uint64_t>(block.size(), n - done));
    const ssize_t got = ::pread(f.fd, block.data(), want, static_cast<off_t>(offset + done));
    EGOM2P_CHECK(got >= 0, IoError, "{}: read failed at byte {}: {}", path, offset + done, std::strerror(errno));
    EGOM2P_CHECK(got > 0, DataError, "{}: truncated: {} bytes expected from byte {}, the file ends at byte {}", path, n,
                 offset, offset + done);
    crc = crc32c(block.data(), static_cast<size_t>(got), crc);
    done += static_cast<uint64_t>(got);
  }
  return crc;
}

}  // namespace egom2p
