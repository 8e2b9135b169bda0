#pragma once
// The readers the fuzzer feeds, one per kind of outside file.

#include <string>

namespace egom2p::fuzz {

struct Target {
  std::string kind;
  std::string extension;  // of the case file (some readers go by it)
  bool text = false;      // mutated as text
  void (*read)(const std::string& data, const std::string& path);
};

/// Null for an unknown kind.
const Target* find_target(const std::string& kind);

/// Writes `data` to `path` and reads it; true when it ended in a value or an egom2p::Error
/// (anything else is reported on stderr).
bool run_case(const Target& target, const std::string& data, const std::string& path);

}  // namespace egom2p::fuzz
