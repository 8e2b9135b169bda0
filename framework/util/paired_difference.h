// How sure a comparison of two methods on the same clips is: the mean of the per-clip
// differences with its normal-approximation confidence interval. Benchmark wins on a few dozen
// clips are often within the noise; the interval says so.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p {

struct PairedDifference {
  double mean = 0;        // mean of b[i] - a[i]
  double half_width = 0;  // z * sample standard deviation / sqrt(n); 0 for n = 1
  int64_t n = 0;
  /// The interval excludes 0: b is reliably above (mean > 0) or below a.
  bool significant() const { return n > 1 && (mean - half_width > 0 || mean + half_width < 0); }
};

/// b - a, pair by pair, with a z-interval (1.96: 95 %). UsageError when the
/// lengths differ or are 0; NaN pairs are skipped (a clip a metric is undefined on).
PairedDifference paired_difference(const std::vector<double>& a, const std::vector<double>& b, double z = 1.96);

/// For each item i, another item j != i, of another group where one exists: the partner whose
/// conditions a control decodes item i from ("does the model read its own input, or would any
/// input do?"). Items are searched from half the list away, so on an evenly spaced list of clips
/// the partner is far in the split; items of one group only get a partner of the same group.
/// Deterministic; empty for fewer than 2 items.
std::vector<int64_t> partners_of_other_groups(const std::vector<std::string>& groups);

}  // namespace egom2p
