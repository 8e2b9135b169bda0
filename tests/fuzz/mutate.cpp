#include "tests/fuzz/mutate.h"

#include <array>
#include <string_view>

namespace egom2p::fuzz {
namespace {

size_t pick(std::mt19937_64& rng, size_t n) { return n == 0 ? 0 : static_cast<size_t>(rng() % n); }

// Where a line starts at or before `at`.
size_t line_start(const std::string& s, size_t at) {
  const size_t nl = at == 0 ? std::string::npos : s.rfind('\n', at - 1);
  return nl == std::string::npos ? 0 : nl + 1;
}

constexpr std::array<std::string_view, 34> kTokens = {"\n",
                                                      " ",
                                                      "\t",
                                                      ",",
                                                      ":",
                                                      ": ",
                                                      "- ",
                                                      "#",
                                                      "[",
                                                      "]",
                                                      "{",
                                                      "}",
                                                      "\"",
                                                      "'",
                                                      "&a ",
                                                      "*a",
                                                      "!!binary ",
                                                      "? ",
                                                      "|",
                                                      ">",
                                                      "%YAML 1.2\n",
                                                      "---\n",
                                                      "nan",
                                                      "inf",
                                                      "-inf",
                                                      "1e400",
                                                      "-1",
                                                      "0",
                                                      "18446744073709551617",
                                                      "0x1p-1080",
                                                      "1.5.2",
                                                      "true",
                                                      "~",
                                                      "\xff\xfe"};

}  // namespace

std::string mutate_bytes(const std::string& seed, std::mt19937_64& rng) {
  std::string s = seed;
  const int kind = static_cast<int>(rng() % 3);
  if (kind != 1 && !s.empty()) s.resize(pick(rng, s.size()));
  if (kind != 0 && !s.empty()) {
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < flips; ++i) {
      size_t at = pick(rng, s.size());
      if (rng() % 2 && s.size() > 8192) at = rng() % 2 ? pick(rng, 4096) : s.size() - 1 - pick(rng, 4096);
      s[at] = static_cast<char>(rng() % 3 == 0 ? 0xFF : rng() % 256);
    }
  }
  return s;
}

std::string mutate_text(const std::string& seed, std::mt19937_64& rng) {
  std::string s = seed;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const size_t at = pick(rng, s.size() + 1);
    switch (rng() % 6) {
      case 0:  // a token where the parser branches
        s.insert(at, kTokens[pick(rng, kTokens.size())]);
        break;
      case 1: {  // a token in place of the next few characters
        const std::string_view t = kTokens[pick(rng, kTokens.size())];
        s.replace(at, 1 + pick(rng, 6), t);
        break;
      }
      case 2: {  // a line dropped
        const size_t start = line_start(s, at), end = s.find('\n', at);
        s.erase(start, end == std::string::npos ? std::string::npos : end - start + 1);
        break;
      }
      case 3: {  // a line repeated
        const size_t start = line_start(s, at), end = s.find('\n', at);
        s.insert(start, s.substr(start, end == std::string::npos ? std::string::npos : end - start + 1));
        break;
      }
      case 4:  // cut short
        s.resize(at);
        break;
      default:
        s = mutate_bytes(s, rng);
    }
  }
  return s;
}

}  // namespace egom2p::fuzz
