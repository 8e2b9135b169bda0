#include "pipeline/bench_sources.h"

#include "framework/modality/modality.h"

#include <ATen/ATen.h>

namespace egom2p::pipeline {

std::vector<TokenModalityInfo> bench_modalities(const Config& config) {
  std::vector<TokenModalityInfo> out;
  for (const auto& m : config.modalities()) {
    const TokenLayout layout = m->layout();
    if (layout.num_tokens() > 0 && layout.codebook_size <= 65536)
      out.push_back({m->name(), layout, "(bench: random tokens)", "crc32c:00000000"});
  }
  return out;
}

bool bench_has(int64_t dataset, int64_t modality, int64_t num_modalities) {
  return dataset == 0 || (dataset - 1) % num_modalities != modality;
}

RandomTokenSource::RandomTokenSource(const std::vector<TokenModalityInfo>& mods, int64_t clips_per_dataset)
    : num_mod_(static_cast<int64_t>(mods.size())) {
  for (int64_t d = 0; d < 4; ++d) {
    clips_.emplace_back();
    for (int64_t c = 0; c < clips_per_dataset * (4 - d); ++c) {
      std::vector<at::Tensor> t(mods.size());
      for (int64_t m = 0; m < num_mod_; ++m)
        if (bench_has(d, m, num_mod_)) {
          const TokenLayout& l = mods[static_cast<size_t>(m)].layout;
          t[static_cast<size_t>(m)] = at::randint(l.codebook_size, {l.num_tokens()}, at::kLong);
        }
      clips_.back().push_back(std::move(t));
    }
  }
}

std::vector<int64_t> RandomTokenSource::dataset_sizes() const {
  std::vector<int64_t> n;
  for (const auto& d : clips_) n.push_back(static_cast<int64_t>(d.size()));
  return n;
}

std::vector<at::Tensor> RandomTokenSource::tokens(int64_t dataset, int64_t clip) const {
  return clips_[static_cast<size_t>(dataset)][static_cast<size_t>(clip)];
}

}  // namespace egom2p::pipeline
