#include "framework/tokens/wds_pattern.h"

#include "framework/runtime/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace egom2p {
namespace {

/// The alternatives of one brace group's body: "a,b" or "000..040".
std::vector<std::string> group_values(const std::string& body, const std::string& pattern) {
  const size_t dots = body.find("..");
  const auto is_int = [](const std::string& s) {
    const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
    return !s.empty() && s != "-" && std::all_of(s.begin() + (s[0] == '-' ? 1 : 0), s.end(), digit);
  };
  if (body.find(',') == std::string::npos && dots != std::string::npos && is_int(body.substr(0, dots)) &&
      is_int(body.substr(dots + 2))) {
    const std::string a = body.substr(0, dots), b = body.substr(dots + 2);
    const bool padded = (a.size() > 1 && a[0] == '0') || (b.size() > 1 && b[0] == '0');
    const size_t width = padded ? std::max(a.size(), b.size()) : 0;
    const long long from = std::stoll(a), to = std::stoll(b);
    EGOM2P_CHECK(std::llabs(to - from) < 10000000, UsageError, "{}: the range {{{}}} is too long", pattern, body);
    std::vector<std::string> out;
    for (long long v = from;; v += from <= to ? 1 : -1) {
      out.push_back(fmt::format("{:0{}}", v, width));
      if (v == to) break;
    }
    return out;
  }
  std::vector<std::string> out;
  size_t start = 0;
  for (size_t comma; (comma = body.find(',', start)) != std::string::npos; start = comma + 1)
    out.push_back(body.substr(start, comma - start));
  out.push_back(body.substr(start));
  return out;
}

}  // namespace

std::vector<std::string> brace_expand(const std::string& pattern) {
  std::vector<std::string> out{""};
  for (size_t i = 0; i < pattern.size();) {
    const size_t open = pattern.find('{', i), close = pattern.find('}', i);
    if (open == std::string::npos) {
      EGOM2P_CHECK(close == std::string::npos, UsageError, "{}: a '}}' without its '{{'", pattern);
      for (auto& o : out) o += pattern.substr(i);
      break;
    }
    EGOM2P_CHECK(close != std::string::npos && close > open, UsageError, "{}: a '{{' without its '}}'", pattern);
    EGOM2P_CHECK(pattern.find('{', open + 1) > close, UsageError, "{}: nested braces are not supported", pattern);
    const std::vector<std::string> values = group_values(pattern.substr(open + 1, close - open - 1), pattern);
    std::vector<std::string> next;
    for (const auto& o : out)
      for (const auto& v : values) next.push_back(o + pattern.substr(i, open - i) + v);
    out = std::move(next);
    i = close + 1;
  }
  return out;
}

bool is_data_path_pattern(const std::string& s) {
  return s.find('[') != std::string::npos || s.find('{') != std::string::npos;
}

WdsDataPath parse_data_path(const std::string& pattern) {
  const size_t open = pattern.find('['), close = pattern.find(']');
  EGOM2P_CHECK(open != std::string::npos && close != std::string::npos && close > open + 1, UsageError,
               "{}: expected a data_path with a [modality,...] folder (<root>/[rgb,cam]/<dataset>/shard-{{0..N}}.tar)",
               pattern);
  const size_t slash = pattern.find('/', close + 2);
  EGOM2P_CHECK(close + 1 < pattern.size() && pattern[close + 1] == '/' && slash != std::string::npos, UsageError,
               "{}: expected a dataset folder after the [modality,...] folder", pattern);
  WdsDataPath p;
  p.dataset = pattern.substr(close + 2, slash - close - 2);
  p.modalities = group_values(pattern.substr(open + 1, close - open - 1), pattern);
  for (const std::string& m : p.modalities)
    p.shards.push_back(brace_expand(pattern.substr(0, open) + m + pattern.substr(close + 1)));
  return p;
}

}  // namespace egom2p
