#include "framework/io/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/io/atomic_write.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"

namespace egom2p {
namespace {

constexpr uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr uint32_t kEnd64Sig = 0x06064b50, kLocator64Sig = 0x07064b50;
constexpr size_t kAlign = 64;  // torch.save aligns each entry's data (mmap-friendly)

/// Little-endian reads bounded by the mapping: DataError past its end.
class Bytes {
 public:
  Bytes(const unsigned char* data, size_t size, const std::string& path) : data_(data), size_(size), path_(path) {}
  void need(uint64_t offset, uint64_t n, const char* what) const {
    if (offset > size_ || n > size_ - offset)
      throw DataError(fmt::format("{}: truncated zip archive ({} at byte {} runs past the end, {} bytes)", path_, what,
                                  offset, size_));
  }
  template <class T>
  T get(uint64_t offset, const char* what) const {
    need(offset, sizeof(T), what);
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(data_[offset + i]) << (8 * i));
    return v;
  }
  const unsigned char* at(uint64_t offset) const { return data_ + offset; }
  size_t size() const { return size_; }

 private:
  const unsigned char* data_;
  size_t size_;
  const std::string& path_;
};

uint64_t find_end_record(const Bytes& b, const std::string& path) {
  const uint64_t min_end = 22;
  EGOM2P_CHECK(b.size() >= min_end, DataError, "{}: not a zip archive ({} bytes)", path, b.size());
  const uint64_t lowest = b.size() > min_end + 65535 ? b.size() - min_end - 65535 : 0;
  for (uint64_t pos = b.size() - min_end + 1; pos-- > lowest;)
    if (b.get<uint32_t>(pos, "end record") == kEndSig) return pos;
  throw DataError(fmt::format("{}: not a zip archive (no end of central directory record)", path));
}

/// Replaces the 0xFFFFFFFF fields of a central header by their zip64 extra values.
void apply_zip64_extra(const Bytes& b, const std::string& path, uint64_t extra, uint16_t extra_len, ZipEntry& e,
                       bool big_size, bool big_comp, bool big_offset) {
  for (uint64_t p = extra; p + 4 <= extra + extra_len;) {
    const auto id = b.get<uint16_t>(p, "extra field"), len = b.get<uint16_t>(p + 2, "extra field");
    if (id == 0x0001) {
      uint64_t q = p + 4;
      const uint64_t end = q + len;
      auto next = [&](uint64_t& field) {
        if (q + 8 > end) throw DataError(fmt::format("{}: entry {}: zip64 extra field too short", path, e.name));
        field = b.get<uint64_t>(q, "zip64 field");
        q += 8;
      };
      if (big_size) next(e.size);
      if (big_comp) next(e.compressed_size);
      if (big_offset) next(e.local_header);
      return;
    }
    p += 4 + len;
  }
}

/// Inflates raw deflate data into exactly `size` bytes at `out`.
void inflate_raw(const unsigned char* data, uint64_t n, unsigned char* out, uint64_t size, const std::string& where) {
  z_stream z{};
  EGOM2P_CHECK(inflateInit2(&z, -MAX_WBITS) == Z_OK, DataError, "{}: cannot start inflate", where);
  z.next_in = const_cast<unsigned char*>(data);
  z.avail_in = static_cast<uInt>(std::min<uint64_t>(n, UINT32_MAX));
  z.next_out = out;
  z.avail_out = static_cast<uInt>(std::min<uint64_t>(size, UINT32_MAX));
  const int rc = inflate(&z, Z_FINISH);
  const uint64_t produced = z.total_out;
  inflateEnd(&z);
  EGOM2P_CHECK(rc == Z_STREAM_END && produced == size, DataError, "{}: corrupt deflate data ({} of {} bytes inflated)",
               where, produced, size);
}

uint32_t crc_of(const void* data, size_t size) {
  const auto* bytes = static_cast<const Bytef*>(data);
  uLong crc = crc32(0L, Z_NULL, 0);
  for (size_t off = 0; off < size;) {
    const auto n = static_cast<uInt>(std::min<size_t>(size - off, 1u << 30));
    crc = crc32(crc, bytes + off, n);
    off += n;
  }
  return static_cast<uint32_t>(crc);
}

}  // namespace

bool looks_like_zip(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  return in.read(magic, 4) && std::memcmp(magic, "PK\x03\x04", 4) == 0;
}

ZipReader::ZipReader(const std::string& path) : path_(path) {
  auto file = std::make_shared<MappedFile>(path);
  data_ = file->data();
  size_ = file->size();
  owner_ = std::move(file);
  read_central_directory();
}

ZipReader::ZipReader(std::string name, std::shared_ptr<const std::string> bytes) : path_(std::move(name)) {
  data_ = reinterpret_cast<const unsigned char*>(bytes->data());
  size_ = bytes->size();
  owner_ = std::move(bytes);
  read_central_directory();
}

ZipReader::~ZipReader() = default;

void ZipReader::read_central_directory() {
  const Bytes b(data_, size_, path_);
  const uint64_t end = find_end_record(b, path_);
  uint64_t count = b.get<uint16_t>(end + 10, "end record");
  uint64_t cd_size = b.get<uint32_t>(end + 12, "end record"), cd_offset = b.get<uint32_t>(end + 16, "end record");
  if ((count == 0xFFFF || cd_size == 0xFFFFFFFF || cd_offset == 0xFFFFFFFF) && end >= 20 &&
      b.get<uint32_t>(end - 20, "zip64 locator") == kLocator64Sig) {
    const uint64_t end64 = b.get<uint64_t>(end - 12, "zip64 locator");
    EGOM2P_CHECK(b.get<uint32_t>(end64, "zip64 end record") == kEnd64Sig, DataError,
                 "{}: corrupt zip archive (bad zip64 end record)", path_);
    count = b.get<uint64_t>(end64 + 32, "zip64 end record");
    cd_size = b.get<uint64_t>(end64 + 40, "zip64 end record");
    cd_offset = b.get<uint64_t>(end64 + 48, "zip64 end record");
  }
  b.need(cd_offset, cd_size, "central directory");
  EGOM2P_CHECK(count <= cd_size / 46, DataError, "{}: corrupt zip archive ({} entries in a {}-byte directory)", path_,
               count, cd_size);
  uint64_t p = cd_offset;
  for (uint64_t i = 0; i < count; ++i) {
    EGOM2P_CHECK(b.get<uint32_t>(p, "central header") == kCentralSig, DataError,
                 "{}: corrupt zip archive (central header {} of {} is bad)", path_, i, count);
    ZipEntry e;
    e.method = b.get<uint16_t>(p + 10, "central header");
    e.crc32 = b.get<uint32_t>(p + 16, "central header");
    e.compressed_size = b.get<uint32_t>(p + 20, "central header");
    e.size = b.get<uint32_t>(p + 24, "central header");
    const auto name_len = b.get<uint16_t>(p + 28, "central header"),
               extra_len = b.get<uint16_t>(p + 30, "central header");
    const auto comment_len = b.get<uint16_t>(p + 32, "central header");
    e.local_header = b.get<uint32_t>(p + 42, "central header");
    b.need(p + 46, static_cast<uint64_t>(name_len) + extra_len + comment_len, "entry name");
    e.name.assign(reinterpret_cast<const char*>(b.at(p + 46)), name_len);
    apply_zip64_extra(b, path_, p + 46 + name_len, extra_len, e, e.size == 0xFFFFFFFF, e.compressed_size == 0xFFFFFFFF,
                      e.local_header == 0xFFFFFFFF);
    entries_.push_back(std::move(e));
    p += 46 + name_len + extra_len + comment_len;
  }
}

const ZipEntry* ZipReader::find(std::string_view name) const {
  for (const ZipEntry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

void ZipReader::read_into(const ZipEntry& e, void* out) const {
  const Bytes b(data_, size_, path_);
  const std::string where = fmt::format("{}: entry {}", path_, e.name);
  EGOM2P_CHECK(b.get<uint32_t>(e.local_header, "local header") == kLocalSig, DataError,
               "{}: corrupt zip archive (bad local header)", where);
  const uint64_t data = e.local_header + 30 + b.get<uint16_t>(e.local_header + 26, "local header") +
                        b.get<uint16_t>(e.local_header + 28, "local header");
  b.need(data, e.compressed_size, e.name.c_str());
  check_size(e);
  if (e.method == 0) {
    if (e.size > 0) std::memcpy(out, b.at(data), e.size);
  } else if (e.method == 8) {
    inflate_raw(b.at(data), e.compressed_size, static_cast<unsigned char*>(out), e.size, where);
  } else {
    throw DataError(fmt::format("{}: compression method {} (expected 0 stored or 8 deflate)", where, e.method));
  }
  EGOM2P_CHECK(crc_of(out, e.size) == e.crc32, DataError, "{}: CRC mismatch (the archive is corrupt)", where);
}

void ZipReader::check_size(const ZipEntry& e) const {
  EGOM2P_CHECK(e.size <= (uint64_t{1} << 40), DataError, "{}: entry {}: implausible size {}", path_, e.name, e.size);
  EGOM2P_CHECK(e.compressed_size <= size_, DataError, "{}: entry {}: {} compressed bytes in a {}-byte file", path_,
               e.name, e.compressed_size, size_);
  EGOM2P_CHECK(e.method != 0 || e.size == e.compressed_size, DataError,
               "{}: entry {}: stored entry of {} bytes claims {}", path_, e.name, e.compressed_size, e.size);
  EGOM2P_CHECK(e.method != 8 || e.size <= 1032 * e.compressed_size + 1024, DataError,
               "{}: entry {}: {} deflated bytes cannot inflate to {}", path_, e.name, e.compressed_size, e.size);
}

std::string ZipReader::read(const ZipEntry& e) const {
  check_size(e);
  std::string out(e.size, '\0');
  read_into(e, out.data());
  return out;
}

std::string ZipReader::read(std::string_view name) const {
  const ZipEntry* e = find(name);
  EGOM2P_CHECK(e, DataError, "{}: no entry '{}' in the archive", path_, name);
  return read(*e);
}

void ZipWriter::add(std::string name, std::string data) { entries_.emplace_back(std::move(name), std::move(data)); }

namespace {
void put16(std::string& s, uint64_t v) {
  for (int i = 0; i < 2; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put32(std::string& s, uint64_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
}  // namespace

void ZipWriter::write(const std::string& path) const {
  AtomicFile file(path);
  emit(file.stream(), path);
  EGOM2P_CHECK(file.stream().good(), IoError, "{}: write failed (disk full?)", path);
  file.commit();
}

std::string ZipWriter::bytes(const std::string& name) const {
  std::ostringstream out;
  emit(out, name);
  return std::move(out).str();
}

void ZipWriter::emit(std::ostream& out, const std::string& path) const {
  EGOM2P_CHECK(entries_.size() < 0xFFFF, IoError, "{}: {} entries (zip64 writing is not supported)", path,
               entries_.size());
  std::string central;
  uint64_t offset = 0;
  for (const auto& [name, data] : entries_) {
    EGOM2P_CHECK(data.size() < 0xFFFFFFFFull && offset < 0xFFFFFFFFull, IoError,
                 "{}: entry {} past 4 GiB (zip64 writing is not supported)", path, name);
    const uint32_t crc = crc_of(data.data(), data.size());
    // Padding in a private extra field puts the data on a 64-byte boundary.
    const uint64_t unpadded = offset + 30 + name.size() + 4;
    const uint64_t pad = (kAlign - unpadded % kAlign) % kAlign;
    std::string local;
    put32(local, kLocalSig);
    put16(local, 20), put16(local, 0), put16(local, 0), put16(local, 0),
        put16(local, 0x21);  // version, flags, stored, time, date
    put32(local, crc), put32(local, data.size()), put32(local, data.size());
    put16(local, name.size()), put16(local, 4 + pad);
    local += name;
    put16(local, 0x4246), put16(local, pad);  // "FB": torch.save's padding record
    local.append(pad, 'Z');
    out.write(local.data(), static_cast<std::streamsize>(local.size()));
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    put32(central, kCentralSig);
    put16(central, 20), put16(central, 20), put16(central, 0), put16(central, 0), put16(central, 0),
        put16(central, 0x21);
    put32(central, crc), put32(central, data.size()), put32(central, data.size());
    put16(central, name.size()), put16(central, 0), put16(central, 0), put16(central, 0), put16(central, 0);
    put32(central, 0), put32(central, offset);
    central += name;
    offset += local.size() + data.size();
  }
  std::string end;
  put32(end, kEndSig);
  put16(end, 0), put16(end, 0), put16(end, entries_.size()), put16(end, entries_.size());
  put32(end, central.size()), put32(end, offset), put16(end, 0);
  out.write(central.data(), static_cast<std::streamsize>(central.size()));
  out.write(end.data(), static_cast<std::streamsize>(end.size()));
}

}  // namespace egom2p
