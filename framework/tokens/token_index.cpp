#include "framework/tokens/token_index.h"
#include "framework/tokens/token_store.h"

#include "framework/config/yaml_file_parser.h"
#include "framework/io/atomic_write.h"
#include "framework/io/file_read.h"
#include "framework/io/mapped_file.h"
#include "framework/runtime/error.h"
#include "framework/tokens/token_format.h"
#include "framework/util/crc32c.h"
#include "framework/util/text_util.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace egom2p {
namespace fs = std::filesystem;
using namespace token_format;

// ---------------------------------------------------------------------------------------------
// Chunk index

std::vector<int64_t> TokenChunkIndex::shard_rows(int64_t num_modalities) const {
  std::vector<int64_t> n(static_cast<size_t>(num_modalities), 0);
  for (const auto& r : rows)
    for (int64_t m = 0; m < num_modalities; ++m)
      if (r[static_cast<size_t>(m)] >= 0) ++n[static_cast<size_t>(m)];
  return n;
}

void write_token_index(const std::string& path, const TokenChunkIndex& index, int64_t num_modalities) {
  TORCH_CHECK(index.rows.size() == index.ids.size(), "index: one row list per clip");
  std::string body;
  for (size_t c = 0; c < index.ids.size(); ++c) {
    const std::string& id = index.ids[c];
    TORCH_CHECK(id.size() < 65536 && index.rows[c].size() == static_cast<size_t>(num_modalities), "index entry");
    const auto len = static_cast<uint16_t>(id.size());
    body.append(reinterpret_cast<const char*>(&len), 2).append(id);
    body.append(reinterpret_cast<const char*>(index.rows[c].data()), 4 * index.rows[c].size());
  }
  std::string out(kIndexHeader, '\0');
  std::memcpy(out.data(), kIndexMagic, 8);
  put<uint32_t>(out, 8, static_cast<uint32_t>(kTokenFormatVersion));
  put<uint32_t>(out, 12, static_cast<uint32_t>(num_modalities));
  put<uint64_t>(out, 16, index.ids.size());
  put<uint64_t>(out, 24, body.size());
  put<uint32_t>(out, 32, crc32c(body));
  put<uint32_t>(out, 36, crc32c(out.data(), 36));
  fs::create_directories(fs::path(path).parent_path());
  write_file_atomic(path, out + body);
}

TokenChunkIndex read_token_index(const std::string& path, int64_t num_modalities) {
  const std::string data = read_file(path);
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  EGOM2P_CHECK(data.size() >= kIndexHeader && std::memcmp(p, kIndexMagic, 8) == 0, DataError,
               "{}: not a token index (bad magic or shorter than its header)", path);
  check_version(path, get<uint32_t>(p, 8), "token index");
  EGOM2P_CHECK(get<uint32_t>(p, 36) == crc32c(p, 36), DataError, "{}: header checksum mismatch (damaged file)", path);
  EGOM2P_CHECK(get<uint32_t>(p, 12) == static_cast<uint32_t>(num_modalities), DataError,
               "{}: indexes {} modalities, the manifest lists {}", path, get<uint32_t>(p, 12), num_modalities);
  const uint64_t clips = get<uint64_t>(p, 16), body = get<uint64_t>(p, 24);
  EGOM2P_CHECK(data.size() == kIndexHeader + body, DataError, "{}: truncated: {} bytes, the header says {}", path,
               data.size(), kIndexHeader + body);
  EGOM2P_CHECK(get<uint32_t>(p, 32) == crc32c(p + kIndexHeader, body), DataError,
               "{}: checksum mismatch (damaged file)", path);
  TokenChunkIndex index;
  size_t at = kIndexHeader;
  const size_t row_bytes = 4 * static_cast<size_t>(num_modalities);
  for (uint64_t c = 0; c < clips; ++c) {
    EGOM2P_CHECK(at + 2 <= data.size(), DataError, "{}: entry {} runs past the end", path, c);
    const size_t len = get<uint16_t>(p, at);
    EGOM2P_CHECK(at + 2 + len + row_bytes <= data.size(), DataError, "{}: entry {} runs past the end", path, c);
    index.ids.emplace_back(data, at + 2, len);
    std::vector<int32_t> rows(static_cast<size_t>(num_modalities));
    std::memcpy(rows.data(), p + at + 2 + len, row_bytes);
    index.rows.push_back(std::move(rows));
    at += 2 + len + row_bytes;
  }
  EGOM2P_CHECK(at == data.size(), DataError, "{}: {} bytes after the last entry", path, data.size() - at);
  return index;
}

}  // namespace egom2p
