#include "framework/config/size_literal.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace egom2p {
namespace {

double suffix_multiplier(char c) {
  switch (c) {
    case 'k':
    case 'K':
      return 1e3;
    case 'M':
      return 1e6;
    case 'B':
    case 'G':
      return 1e9;
    case 'T':
      return 1e12;
    default:
      return 0;
  }
}

// Splits "1.5B" into 1.5 and 1e9; rejects trailing garbage, empty numbers, inf and nan.
std::optional<double> parse_with_suffix(std::string_view text) {
  std::string s(text);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
  if (s.empty()) return std::nullopt;
  double multiplier = 1;
  if (const double m = suffix_multiplier(s.back()); m != 0) {
    multiplier = m;
    s.pop_back();
    if (s.empty()) return std::nullopt;
  }
  for (char c : s) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E'))
      return std::nullopt;  // strtod would also take "inf", "nan", hex floats
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v * multiplier;
}

}  // namespace

std::optional<int64_t> parse_count(std::string_view text) {
  const auto v = parse_with_suffix(text);
  if (!v) return std::nullopt;
  const double rounded = std::round(*v);
  // The value must be whole; allow the rounding noise of "1.1B" = 1.1 * 1e9.
  if (std::abs(*v - rounded) > 1e-9 * std::max(1.0, std::abs(*v))) return std::nullopt;
  if (rounded >= 9.2e18 || rounded <= -9.2e18) return std::nullopt;
  return static_cast<int64_t>(rounded);
}

std::optional<double> parse_real(std::string_view text) { return parse_with_suffix(text); }

}  // namespace egom2p
