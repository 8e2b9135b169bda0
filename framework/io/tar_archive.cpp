#include "framework/io/tar_archive.h"

#include "framework/io/atomic_write.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace egom2p {
namespace {

constexpr uint64_t kBlock = 512;

uint64_t round_up(uint64_t n) { return (n + kBlock - 1) / kBlock * kBlock; }

/// A numeric header field: octal digits (NUL or space terminated), or GNU base-256 when the
/// first byte has its high bit set. -1 when it is neither.
int64_t header_number(const unsigned char* field, size_t width) {
  if (field[0] & 0x80) {
    if (field[0] != 0x80) return -1;  // negative, or more than 63 bits
    uint64_t v = 0;
    for (size_t i = 1; i < width; ++i) {
      if (v >> 55) return -1;
      v = v << 8 | field[i];
    }
    return static_cast<int64_t>(v);
  }
  size_t i = 0;
  while (i < width && (field[i] == ' ' || field[i] == 0)) ++i;
  uint64_t v = 0;
  bool digits = false;
  for (; i < width && field[i] >= '0' && field[i] <= '7'; ++i, digits = true) v = v * 8 + (field[i] - '0');
  for (; i < width; ++i)
    if (field[i] != ' ' && field[i] != 0) return -1;
  return digits ? static_cast<int64_t>(v) : 0;
}

/// The header sum with the checksum field read as spaces (POSIX counts bytes unsigned; old
/// writers summed them signed: both are accepted, as Python's tarfile does).
bool checksum_ok(const unsigned char* h) {
  int64_t unsigned_sum = 8 * ' ', signed_sum = 8 * ' ';
  for (size_t i = 0; i < kBlock; ++i) {
    if (i >= 148 && i < 156) continue;
    unsigned_sum += h[i];
    signed_sum += static_cast<signed char>(h[i]);
  }
  const int64_t stored = header_number(h + 148, 8);
  return stored == unsigned_sum || stored == signed_sum;
}

std::string field_text(const unsigned char* field, size_t width) {
  const auto* c = reinterpret_cast<const char*>(field);
  return std::string(c, strnlen(c, width));
}

/// The `path` record of a pax extended header ("<len> path=<value>\n" records), or "".
std::string pax_path(std::string_view records) {
  std::string path;
  while (!records.empty()) {
    const size_t space = records.find(' ');
    if (space == std::string_view::npos) break;
    size_t len = 0;
    for (size_t i = 0; i < space; ++i) {
      if (records[i] < '0' || records[i] > '9') return path;
      len = len * 10 + static_cast<size_t>(records[i] - '0');
    }
    if (len <= space + 1 || len > records.size()) break;
    const std::string_view record = records.substr(space + 1, len - space - 2);  // without the newline
    if (record.rfind("path=", 0) == 0) path = std::string(record.substr(5));
    records.remove_prefix(len);
  }
  return path;
}

void put_octal(std::string& header, size_t at, size_t width, uint64_t value) {
  const std::string digits = fmt::format("{:0{}o}", value, width - 1);
  std::memcpy(header.data() + at, digits.data(), width - 1);
}

}  // namespace

TarReader::TarReader(const std::string& path) : path_(path), file_(std::make_unique<MappedFile>(path)) {
  const unsigned char* d = file_->data();
  const uint64_t size = file_->size();
  EGOM2P_CHECK(size >= kBlock, DataError, "{}: not a tar archive ({} bytes)", path, size);
  std::string long_name;  // from a pax or GNU long-name member, for the next member
  for (uint64_t pos = 0; pos < size;) {
    EGOM2P_CHECK(pos + kBlock <= size, DataError, "{}: truncated: a partial header at byte {}", path, pos);
    const unsigned char* h = d + pos;
    if (std::all_of(h, h + kBlock, [](unsigned char c) { return c == 0; })) break;  // end of archive
    EGOM2P_CHECK(checksum_ok(h), DataError, "{}: {} at byte {} (header checksum mismatch)", path,
                 pos == 0 ? "not a tar archive" : "damaged member header", pos);
    const int64_t n = header_number(h + 124, 12);
    EGOM2P_CHECK(n >= 0, DataError, "{}: the member header at byte {} has no valid size", path, pos);
    const uint64_t data = pos + kBlock, len = static_cast<uint64_t>(n);
    std::string name = field_text(h, 100);
    if (std::memcmp(h + 257, "ustar", 5) == 0 && h[345] != 0) name = field_text(h + 345, 155) + "/" + name;
    EGOM2P_CHECK(len <= size - data, DataError,
                 "{}: truncated: member {} needs {} bytes, the file has {} after its header", path,
                 long_name.empty() ? name : long_name, len, size - data);
    const std::string_view body(reinterpret_cast<const char*>(d + data), len);
    const char type = static_cast<char>(h[156]);
    if (type == 'x') {
      long_name = pax_path(body);
    } else if (type == 'L') {
      long_name = std::string(body.substr(0, body.find('\0')));
    } else if (type != 'g') {
      if (type == '0' || type == '\0' || type == '7')
        members_.push_back({long_name.empty() ? name : long_name, data, len});
      long_name.clear();
    }
    pos = data + round_up(len);
  }
}

TarReader::~TarReader() = default;

std::shared_ptr<const std::string> TarReader::read(const TarMember& member) const {
  return std::make_shared<const std::string>(reinterpret_cast<const char*>(file_->data() + member.offset), member.size);
}

TarWriter::TarWriter(const std::string& path) : path_(path), file_(std::make_unique<AtomicFile>(path)) {}

TarWriter::~TarWriter() = default;

void TarWriter::add(const std::string& name, std::string_view data) {
  std::string prefix, base = name;
  if (name.size() > 100) {  // ustar: a prefix of up to 155 bytes, split at a '/'
    const size_t slash = name.rfind('/', 155);
    EGOM2P_CHECK(slash != std::string::npos && name.size() - slash - 1 <= 100 && slash > 0, IoError,
                 "{}: member name '{}' is too long for a ustar header", path_, name);
    prefix = name.substr(0, slash);
    base = name.substr(slash + 1);
  }
  std::string h(kBlock, '\0');
  std::memcpy(h.data(), base.data(), base.size());
  put_octal(h, 100, 8, 0644);
  put_octal(h, 108, 8, 0);
  put_octal(h, 116, 8, 0);
  put_octal(h, 124, 12, data.size());
  put_octal(h, 136, 12, 0);
  h[156] = '0';
  std::memcpy(h.data() + 257,
              "ustar\0"
              "00",
              8);
  std::memcpy(h.data() + 345, prefix.data(), prefix.size());
  std::memset(h.data() + 148, ' ', 8);
  uint64_t sum = 0;
  for (unsigned char c : h) sum += c;
  const std::string checksum = fmt::format("{:06o}", sum);
  std::memcpy(h.data() + 148, checksum.data(), 6);
  h[154] = '\0';
  std::ofstream& out = file_->stream();
  out.write(h.data(), kBlock);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  const std::string pad(round_up(data.size()) - data.size(), '\0');
  out.write(pad.data(), static_cast<std::streamsize>(pad.size()));
}

void TarWriter::commit() {
  const std::string end(2 * kBlock, '\0');  // the end-of-archive marker
  file_->stream().write(end.data(), static_cast<std::streamsize>(end.size()));
  file_->stream().flush();
  EGOM2P_CHECK(file_->stream().good(), IoError, "{}: write failed (disk full?)", path_);
  file_->commit();
}

}  // namespace egom2p
