#pragma once
// A per-cell MLP codec, the video tokenizer's `network: cells` beside design.md §5.2's conv network
// (docs/tokenizers.md): each latent cell's pixels (the clip Haar-patched as the conv network sees it, then the patches
// of one cell side by side: temporal x spatial^2 x C values) go through one hidden layer to the FSQ channels, and back.
// No context crosses cells, so it cannot learn what the conv network learns in a long run; on CPU budgets it learns in
// a few hundred steps what the conv network does not: each cell's colour (measured: 23.0 dB with the colour kept
// against 21.5 dB grey at 200 steps on the demo's clips).

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

namespace egom2p::models {

class CellCodecImpl : public torch::nn::Module {
 public:
  /// `cell_values` per cell (C * 8^levels * side^2), `hidden` units, `channels` out (FSQ's).
  CellCodecImpl(int64_t cell_values, int64_t hidden, int64_t channels);
  at::Tensor encode(const at::Tensor& cells);  // [..., cell_values] -> [..., channels]
  at::Tensor decode(const at::Tensor& codes);  // [..., channels] -> [..., cell_values]

 private:
  torch::nn::Linear enc_hidden_{nullptr}, enc_out_{nullptr}, dec_hidden_{nullptr}, dec_out_{nullptr};
};
TORCH_MODULE(CellCodec);

/// Haar bands [B, K, t, h * s, w * s] -> cells [B, t, h, w, K * s * s] (s: patches per cell side).
at::Tensor bands_to_cells(const at::Tensor& bands, int64_t side);
/// The inverse of bands_to_cells.
at::Tensor cells_to_bands(const at::Tensor& cells, int64_t side);

}  // namespace egom2p::models
