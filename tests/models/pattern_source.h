#pragma once
// Token data shared by the EgoM2P training tests (one process and data parallel): two modalities
// of structured tokens — "vid" codes follow the clip's seed, "seq" repeats them, so inputs
// predict targets (an untrained model cannot) — and a dataset without "seq", so batches hold
// modalities without targets now and then.

#include "framework/tokens/sample_stream.h"

#include <ATen/ATen.h>

namespace egom2p::test {

class PatternSource final : public TokenSource {
 public:
  int64_t num_modalities() const override { return 2; }
  std::vector<int64_t> dataset_sizes() const override { return {40, 20}; }
  std::vector<at::Tensor> tokens(int64_t dataset, int64_t clip) const override {
    const int64_t s = clip * 7 + dataset * 3;
    std::vector<at::Tensor> t{(at::arange(8, at::kLong) * (1 + s % 3) + s) % 16, (at::arange(6, at::kLong) + s) % 16};
    if (dataset == 1) t[1] = at::Tensor();  // a dataset without "seq"
    return t;
  }
};

}  // namespace egom2p::test
