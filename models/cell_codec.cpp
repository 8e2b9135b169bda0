#include "models/cell_codec.h"

#include "framework/runtime/error.h"

#include <torch/torch.h>

namespace egom2p::models {

CellCodecImpl::CellCodecImpl(int64_t cell_values, int64_t hidden, int64_t channels) {
  enc_hidden_ = register_module("enc_hidden", torch::nn::Linear(cell_values, hidden));
  enc_out_ = register_module("enc_out", torch::nn::Linear(hidden, channels));
  dec_hidden_ = register_module("dec_hidden", torch::nn::Linear(channels, hidden));
  dec_out_ = register_module("dec_out", torch::nn::Linear(hidden, cell_values));
}

at::Tensor CellCodecImpl::encode(const at::Tensor& cells) { return enc_out_(torch::gelu(enc_hidden_(cells))); }

at::Tensor CellCodecImpl::decode(const at::Tensor& codes) { return dec_out_(torch::gelu(dec_hidden_(codes))); }

at::Tensor bands_to_cells(const at::Tensor& bands, int64_t side) {
  EGOM2P_CHECK(bands.dim() == 5 && bands.size(3) % side == 0 && bands.size(4) % side == 0, DataError,
               "cell codec: expected [B, K, t, h * {0}, w * {0}] bands", side);
  const int64_t b = bands.size(0), k = bands.size(1), t = bands.size(2), h = bands.size(3) / side,
                w = bands.size(4) / side;
  return bands.view({b, k, t, h, side, w, side}).permute({0, 2, 3, 5, 1, 4, 6}).reshape({b, t, h, w, k * side * side});
}

at::Tensor cells_to_bands(const at::Tensor& cells, int64_t side) {
  EGOM2P_CHECK(cells.dim() == 5 && cells.size(4) % (side * side) == 0, DataError,
               "cell codec: expected [B, t, h, w, K * {}] cells", side * side);
  const int64_t b = cells.size(0), t = cells.size(1), h = cells.size(2), w = cells.size(3),
                k = cells.size(4) / (side * side);
  return cells.reshape({b, t, h, w, k, side, side})
      .permute({0, 4, 1, 2, 5, 3, 6})
      .reshape({b, k, t, h * side, w * side});
}

}  // namespace egom2p::models
