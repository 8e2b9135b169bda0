#pragma once
// All clips of a clip store that have one modality, read through its plugin and stacked into
// tensors: what tokenizer training and evaluation iterate over (small streams fit in memory).

#include "framework/modality/clip_signal.h"

#include <string>
#include <vector>

namespace egom2p {

class Modality;

struct ClipTensors {
  ClipSignal signal;             // values [N, ...signal], valid [N, ...]
  std::vector<std::string> ids;  // "<dataset>/<split>/<clip_id>"
  int64_t size() const { return static_cast<int64_t>(ids.size()); }
};

/// Clips of `split` in the given datasets (empty: every dataset of the store) that have the
/// modality; `max_clips` > 0 keeps that many, evenly spaced over them. DataError naming the root
/// when there are none.
ClipTensors load_clip_tensors(const std::string& root, const Modality& modality,
                              const std::vector<std::string>& datasets, const std::string& split,
                              int64_t max_clips = 0);

}  // namespace egom2p
