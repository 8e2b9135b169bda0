#include "framework/paired_difference.h"

#include "framework/error.h"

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

}  // namespace egom2p
