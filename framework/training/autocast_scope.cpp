#include "framework/training/autocast_scope.h"

#include <ATen/autocast_mode.h>

namespace egom2p {

AutocastScope::AutocastScope(bool bf16) : previous_(at::autocast::is_cpu_enabled()) {
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::set_cpu_enabled(bf16);
}

AutocastScope::~AutocastScope() {
  at::autocast::set_cpu_enabled(previous_);
  // Cached bf16 copies of the weights belong to the scope that made them.
  at::autocast::clear_cache();
}

}  // namespace egom2p
