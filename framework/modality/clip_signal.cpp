#include "framework/modality/clip_signal.h"

#include <ATen/ATen.h>

namespace egom2p {

ClipSignal stack_signals(const std::vector<ClipSignal>& clips) {
  std::vector<at::Tensor> values, valid, range;
  for (const ClipSignal& c : clips) {
    values.push_back(c.values);
    valid.push_back(c.valid);
    if (c.range.defined()) range.push_back(c.range);
  }
  ClipSignal out{at::stack(values), at::stack(valid)};
  if (!range.empty() && range.size() == clips.size()) out.range = at::stack(range);
  return out;
}

ClipSignal slice_signals(const ClipSignal& clips, int64_t start, int64_t n) {
  ClipSignal out{clips.values.narrow(0, start, n), clips.valid.narrow(0, start, n)};
  if (clips.range.defined()) out.range = clips.range.narrow(0, start, n);
  return out;
}

}  // namespace egom2p
