#pragma once
// Finite scalar quantization (design.md §5.2; Mentzer et al., as the Cosmos tokenizer uses it): each
// latent channel is squashed by tanh to a bounded range and rounded to one of L_i levels; a code
// is the tuple of levels, its index a mixed-radix number with channel 0 least significant. No
// codebook to learn, no commitment loss; gradients pass the rounding straight through.

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include <cstdint>
#include <vector>

namespace egom2p::models {

class FsqQuantizerImpl : public torch::nn::Module {
 public:
  /// levels: L_i >= 2 per latent channel; the codebook size is their product.
  explicit FsqQuantizerImpl(std::vector<int64_t> levels);

  struct Output {
    at::Tensor codes;    // [..., C] in [-1, 1]: q / (L // 2), straight-through in z
    at::Tensor indices;  // [...] int64 in [0, codebook_size)
  };
  /// z: [..., C] with C = levels().size().
  Output forward(const at::Tensor& z) const;
  /// Codes [..., C] -> indices [...]; the inverse of `codes_of`.
  at::Tensor indices_of(const at::Tensor& codes) const;
  /// Indices [...] -> codes [..., C].
  at::Tensor codes_of(const at::Tensor& indices) const;

  const std::vector<int64_t>& levels() const { return levels_; }
  int64_t codebook_size() const { return codebook_size_; }

 private:
  at::Tensor bound(const at::Tensor& z) const;  // tanh(z + shift) * half_l - offset

  std::vector<int64_t> levels_;
  int64_t codebook_size_ = 1;
  at::Tensor levels_t_, basis_, half_width_;  // buffers [C] (int64, int64, float: L // 2)
  at::Tensor half_l_, offset_, shift_;        // buffers [C] float
};
TORCH_MODULE(FsqQuantizer);

}  // namespace egom2p::models
