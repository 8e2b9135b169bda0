#pragma once
// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78): the checksum of the token database and,
// masked, of TensorBoard's TFRecord framing. crc32c("123456789") = 0xE3069283. Uses the SSE4.2
// crc32 instruction when the CPU has it (~10x a table), a slice-by-8 table otherwise.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace egom2p {

/// CRC-32C of `n` bytes, continuing from `crc` (0 to start): crc32c(b, crc32c(a)) = crc32c(a+b).
uint32_t crc32c(const void* data, size_t n, uint32_t crc = 0);
inline uint32_t crc32c(std::string_view s, uint32_t crc = 0) { return crc32c(s.data(), s.size(), crc); }

/// TFRecord's masked CRC: ((crc >> 15) | (crc << 17)) + 0xa282ead8.
uint32_t mask_crc32c(uint32_t crc);

}  // namespace egom2p
