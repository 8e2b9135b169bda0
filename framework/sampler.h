#pragma once
// The Sampler interface (design.md §3, 7): chooses which token positions of each modality the
// encoder sees and which the decoder predicts, for one sample.

#include "framework/registry.h"

#include <cstdint>
#include <random>
#include <vector>

namespace egom2p {

/// Token positions of one modality in one sample; input and target never overlap.
struct ModalitySelection {
  std::vector<int64_t> input;   // positions visible to the encoder
  std::vector<int64_t> target;  // positions the decoder predicts
};

class Sampler {
 public:
  static constexpr const char* kRegistryName = "sampler";
  virtual ~Sampler() = default;

  /// num_tokens[m]: tokens modality m has in this sample (0 = missing, so never selected).
  /// The generator is the caller's, derived from the run seed (no global RNG).
  virtual std::vector<ModalitySelection> sample(const std::vector<int64_t>& num_tokens,
                                                std::mt19937_64& rng) const = 0;
};

using SamplerRegistry = Registry<Sampler>;
extern template class Registry<Sampler>;

}  // namespace egom2p
