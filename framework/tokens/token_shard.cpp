#include "framework/tokens/token_shard.h"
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
// Shards

void write_token_shard(const std::string& path, const uint16_t* tokens, int64_t rows, int64_t tokens_per_row,
                       int64_t codebook_size) {
  const size_t n = static_cast<size_t>(rows * tokens_per_row);
  for (size_t i = 0; i < n; ++i)
    TORCH_CHECK(tokens[i] < codebook_size, "token ", tokens[i], " >= codebook size ", codebook_size, " for ", path);
  std::string header(kShardHeader, '\0');
  std::memcpy(header.data(), kShardMagic, 8);
  put<uint32_t>(header, 8, static_cast<uint32_t>(kTokenFormatVersion));
  put<uint64_t>(header, 16, static_cast<uint64_t>(rows));
  put<uint64_t>(header, 24, static_cast<uint64_t>(tokens_per_row));
  put<uint64_t>(header, 32, static_cast<uint64_t>(codebook_size));
  put<uint32_t>(header, 40, crc32c(tokens, 2 * n));
  put<uint32_t>(header, 12, crc32c(header.data() + 16, kShardHeader - 16));
  fs::create_directories(fs::path(path).parent_path());
  AtomicFile f(path);
  f.stream().write(header.data(), static_cast<std::streamsize>(header.size()));
  f.stream().write(reinterpret_cast<const char*>(tokens), static_cast<std::streamsize>(2 * n));
  f.commit();
}

TokenShard::TokenShard(const std::string& path, int64_t tokens_per_row, int64_t codebook_size)
    : file_(std::make_unique<MappedFile>(path)), tokens_per_row_(tokens_per_row) {
  const unsigned char* p = file_->data();
  EGOM2P_CHECK(file_->size() >= kShardHeader && std::memcmp(p, kShardMagic, 8) == 0, DataError,
               "{}: not a token shard (bad magic or shorter than its header)", path);
  check_version(path, get<uint32_t>(p, 8), "token shard");
  EGOM2P_CHECK(get<uint32_t>(p, 12) == crc32c(p + 16, kShardHeader - 16), DataError,
               "{}: header checksum mismatch (damaged file)", path);
  rows_ = static_cast<int64_t>(get<uint64_t>(p, 16));
  const auto tpr = static_cast<int64_t>(get<uint64_t>(p, 24));
  const auto codes = static_cast<int64_t>(get<uint64_t>(p, 32));
  EGOM2P_CHECK(tpr == tokens_per_row && codes == codebook_size, DataError,
               "{}: rows of {} tokens of {} codes; the manifest says {} tokens of {} codes", path, tpr, codes,
               tokens_per_row, codebook_size);
  const uint64_t expected = kShardHeader + 2 * static_cast<uint64_t>(rows_ * tpr);
  EGOM2P_CHECK(file_->size() == expected, DataError,
               "{}: truncated: {} bytes, its header says {} rows of {} tokens ({} bytes)", path, file_->size(), rows_,
               tpr, expected);
  crc_ = get<uint32_t>(p, 40);
}

TokenShard::~TokenShard() = default;

const uint16_t* TokenShard::row(int64_t r) const {
  TORCH_CHECK(r >= 0 && r < rows_, "shard row ", r, " of ", rows_, " in ", file_->path());
  return reinterpret_cast<const uint16_t*>(file_->data() + kShardHeader) + r * tokens_per_row_;
}

void TokenShard::release() const { file_->release(); }

void TokenShard::verify() const {
  const uint32_t crc = file_crc32c(file_->path(), kShardHeader, file_->size() - kShardHeader);
  EGOM2P_CHECK(crc == crc_, DataError, "{}: checksum mismatch (damaged file: {:08x} read, {:08x} written)",
               file_->path(), crc, crc_);
}

}  // namespace egom2p
