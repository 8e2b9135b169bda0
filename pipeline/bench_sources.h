#pragma once
// Random token data for the benchmarks (`bench tokendb`, `bench sampler`, `bench train`): every
// registered modality at the config's profile, four datasets of sizes 4 : 3 : 2 : 1 of which
// dataset d > 0 lacks one modality, as real datasets do.

#include "framework/config/config.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/sample_stream.h"
#include "framework/tokens/token_store.h"

#include <chrono>
#include <cstdint>
#include <vector>

namespace egom2p::pipeline {

/// The modalities the benches use, with their layouts under the config.
std::vector<TokenModalityInfo> bench_modalities(const Config& config);
/// Whether bench dataset `dataset` has modality `modality`.
bool bench_has(int64_t dataset, int64_t modality, int64_t num_modalities);

/// Clips of random tokens in memory: what the sampler and training benches draw from.
class RandomTokenSource final : public TokenSource {
 public:
  RandomTokenSource(const std::vector<TokenModalityInfo>& mods, int64_t clips_per_dataset);
  int64_t num_modalities() const override { return num_mod_; }
  std::vector<int64_t> dataset_sizes() const override;
  std::vector<at::Tensor> tokens(int64_t dataset, int64_t clip) const override;

 private:
  std::vector<std::vector<std::vector<at::Tensor>>> clips_;
  int64_t num_mod_ = 0;
};

}  // namespace egom2p::pipeline
