#pragma once
// The fuzzer's deterministic mutators: bytes (truncations and overwrites, favouring the headers
// and the zip directory at the ends of a file) and text (the byte ones plus line edits and
// tokens that YAML, CSV and number parsers branch on).

#include <random>
#include <string>

namespace egom2p::fuzz {

std::string mutate_bytes(const std::string& seed, std::mt19937_64& rng);
std::string mutate_text(const std::string& seed, std::mt19937_64& rng);

}  // namespace egom2p::fuzz
