#include "framework/training/lr_schedule.h"

#include <algorithm>
#include <cmath>

namespace egom2p {

double WarmupCosine::operator()(int64_t at) const {
  if (warmup > 0 && at < warmup) return peak_lr * static_cast<double>(at) / static_cast<double>(warmup);
  if (at >= total || total <= warmup) return min_lr;
  const double progress = static_cast<double>(at - warmup) / static_cast<double>(total - warmup);
  return min_lr + (peak_lr - min_lr) * 0.5 * (1 + std::cos(M_PI * std::clamp(progress, 0.0, 1.0)));
}

}  // namespace egom2p
