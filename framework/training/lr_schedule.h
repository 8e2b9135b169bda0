#pragma once
// Learning-rate schedule of every trainer (design.md §9): linear warmup, then cosine decay to a
// floor, in steps (or any monotone unit, e.g. tokens seen).

#include <cstdint>

namespace egom2p {

struct WarmupCosine {
  double peak_lr = 1e-4;
  double min_lr = 0;
  int64_t warmup = 0;  // units of linear warmup from 0
  int64_t total = 1;   // units of the whole schedule (warmup included)
  /// lr at `at` units: peak * at / warmup during warmup, then
  /// min + (peak - min) (1 + cos(pi (at - warmup) / (total - warmup))) / 2, min after total.
  double operator()(int64_t at) const;
};

}  // namespace egom2p
