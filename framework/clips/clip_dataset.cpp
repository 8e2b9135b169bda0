#include "framework/clips/clip_dataset.h"

#include "framework/clips/clip_store.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/parallel.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <fmt/ranges.h>
#include <algorithm>

namespace egom2p {

ClipTensors load_clip_tensors(const std::string& root, const Modality& modality,
                              const std::vector<std::string>& datasets, const std::string& split, int64_t max_clips) {
  const ClipStore store(root);
  const std::vector<std::string> names = datasets.empty() ? store.datasets() : datasets;
  std::vector<std::pair<std::string, std::string>> having;  // dataset, clip id
  for (const std::string& dataset : names)
    for (const std::string& id : store.clip_ids(dataset, split))
      if (store.open(dataset, split, id).has(modality.name())) having.emplace_back(dataset, id);
  const auto n = static_cast<int64_t>(having.size());
  const int64_t keep = max_clips > 0 ? std::min(max_clips, n) : n;
  // Decoding a clip's video is most of the cost and clips are independent: read them on the
  // runtime's threads (a video tokenizer's ~2800 clips took ~16 s on one).
  std::vector<const std::pair<std::string, std::string>*> picked;
  ClipTensors out;
  for (int64_t i = 0; i < keep; ++i) {
    picked.push_back(&having[static_cast<size_t>(i * n / keep)]);
    out.ids.push_back(picked.back()->first + "/" + split + "/" + picked.back()->second);
  }
  std::vector<ClipSignal> signals(picked.size());
  parallel_for(picked.size(), at::get_num_threads(),
               [&](size_t i) { signals[i] = modality.read(store.open(picked[i]->first, split, picked[i]->second)); });
  std::vector<at::Tensor> values, valid, range;
  for (const ClipSignal& s : signals) {
    values.push_back(s.values);
    valid.push_back(s.valid);
    if (s.range.defined()) range.push_back(s.range);
  }
  EGOM2P_CHECK(!values.empty(), DataError, "{}: no '{}' clips in split '{}' (datasets: {})", root, modality.name(),
               split, names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", ")));
  out.signal.values = at::stack(values);
  out.signal.valid = at::stack(valid);
  if (range.size() == values.size()) out.signal.range = at::stack(range);
  return out;
}

}  // namespace egom2p
