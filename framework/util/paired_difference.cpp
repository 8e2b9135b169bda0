#include "framework/util/paired_difference.h"

#include "framework/runtime/error.h"

#include <cmath>

namespace egom2p {

PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b, double z) {
  EGOM2P_CHECK(!a.empty() && a.size() == b.size(), UsageError,
               "paired difference: {} and {} values; expected the same, non-zero number of pairs", a.size(), b.size());
  PairedDifference d;
  double sum = 0, sum_sq = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double diff = b[i] - a[i];
    if (!std::isfinite(diff)) continue;
    sum += diff;
    sum_sq += diff * diff;
    ++d.n;
  }
  if (d.n == 0) return {NAN, NAN, 0};
  const double n = static_cast<double>(d.n);
  d.mean = sum / n;
  if (d.n > 1) {
    const double var = std::max(0.0, (sum_sq - n * d.mean * d.mean) / (n - 1));
    d.half_width = z * std::sqrt(var / n);
  }
  return d;
}

std::vector<int64_t> partners_of_other_groups(const std::vector<std::string>& groups) {
  const int64_t n = static_cast<int64_t>(groups.size());
  std::vector<int64_t> partner;
  if (n < 2) return partner;
  const int64_t half = (n + 1) / 2;
  for (int64_t i = 0; i < n; ++i) {
    int64_t chosen = (i + half) % n;  // the fallback, one group only: 0 < half < n, so never i
    for (int64_t k = 0; k < n; ++k) {
      const int64_t j = (i + half + k) % n;
      if (j != i && groups[static_cast<size_t>(j)] != groups[static_cast<size_t>(i)]) {
        chosen = j;
        break;
      }
    }
    partner.push_back(chosen);
  }
  return partner;
}

}  // namespace egom2p
