#pragma once
// A modality's standardized signal for one clip, as read from or written to a clip folder.

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

namespace egom2p {

/// values: float [frames, channels(, H, W)] in the modality's standardized units
/// (rgb [-1, 1]; depth normalized inverse depth in [-1, 1]; gaze [0, 1]; cam 9-D).
/// valid: bool, broadcastable to values (rgb/cam [frames]; depth [frames, 1, H, W];
/// gaze [frames]); false marks what a loss or metric must ignore.
struct ClipSignal {
  at::Tensor values;
  at::Tensor valid;
  /// Optional: the per-clip range the standardization mapped onto [-1, 1] (depth: [2] =
  /// inv_min, inv_max in 1/m), so metrics can return to physical units. Undefined otherwise.
  at::Tensor range{};
};

/// The signals of N clips as one [N, ...] signal (range stacked when every clip has one).
ClipSignal stack_signals(const std::vector<ClipSignal>& clips);
/// Clips [start, start + n) of a stacked signal.
ClipSignal slice_signals(const ClipSignal& clips, int64_t start, int64_t n);

}  // namespace egom2p
