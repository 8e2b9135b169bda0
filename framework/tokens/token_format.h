#pragma once
// The token database's binary layouts and the helpers its files share (framework/tokens/token_*.cpp).
// Little-endian, as on every host LibTorch runs on:
//   index: "EGOTKIDX" u32 version u32 modalities u64 clips u64 body_bytes u32 body_crc u32 header_crc
//          (CRC of bytes 0..36), then per clip: u16 id length, id bytes, modalities x i32 row.
//   shard: "EGOTKSHD" u32 version u32 header_crc (CRC of bytes 16..64) u64 rows u64 tokens_per_row
//          u64 codebook_size u32 payload_crc, zeros to byte 64, then rows x tokens_per_row u16.

#include "framework/runtime/error.h"
#include "framework/tokens/token_manifest.h"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace egom2p::token_format {

inline constexpr char kIndexMagic[8] = {'E', 'G', 'O', 'T', 'K', 'I', 'D', 'X'};
inline constexpr char kShardMagic[8] = {'E', 'G', 'O', 'T', 'K', 'S', 'H', 'D'};
inline constexpr size_t kIndexHeader = 40;
inline constexpr size_t kShardHeader = 64;

template <class T>
void put(std::string& out, size_t at, T v) {
  std::memcpy(out.data() + at, &v, sizeof(T));
}
template <class T>
T get(const unsigned char* p, size_t at) {
  T v;
  std::memcpy(&v, p + at, sizeof(T));
  return v;
}

inline void check_version(const std::string& path, uint32_t version, const char* what) {
  EGOM2P_CHECK(version == kTokenFormatVersion, DataError,
               "{}: {} format version {}; this build reads version {} (re-run egom2p tokenize into a new folder)", path,
               what, version, kTokenFormatVersion);
}

inline std::string chunk_name(const std::string& stem, int64_t chunk, const char* ext) {
  return fmt::format("{}-{:05d}.{}", stem, chunk, ext);
}

}  // namespace egom2p::token_format
