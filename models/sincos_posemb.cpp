#include "models/sincos_posemb.h"

#include <ATen/ATen.h>
#include <c10/util/Exception.h>

namespace egom2p::models {
namespace {

// [n, c]: channel 2k = sin(p f_k), 2k + 1 = cos(p f_k), f_k = T^(-2k / c).
at::Tensor interleaved_axis(const at::Tensor& positions, int64_t c, double temperature) {
  const auto opts = positions.options();
  const at::Tensor k = at::arange(c / 2, opts);
  const at::Tensor freq = at::pow(temperature, -2.0 * k / static_cast<double>(c));
  const at::Tensor angle = positions.unsqueeze(1) * freq.unsqueeze(0);  // [n, c/2]
  return at::stack({at::sin(angle), at::cos(angle)}, 2).reshape({positions.size(0), c});
}

}  // namespace

at::Tensor sincos_1d(int64_t n, int64_t dim, double temperature) {
  TORCH_CHECK(n >= 0 && dim > 0 && dim % 2 == 0, "sincos_1d: need n >= 0 and an even dim, got ", n, ", ", dim);
  const auto opts = at::TensorOptions().dtype(at::kDouble);
  const at::Tensor p = at::arange(n, opts);
  const at::Tensor k = at::arange(dim / 2, opts);
  const at::Tensor w = at::pow(temperature, -k / static_cast<double>(dim / 2));
  const at::Tensor angle = p.unsqueeze(1) * w.unsqueeze(0);  // [n, dim/2]
  return at::cat({at::sin(angle), at::cos(angle)}, 1).to(at::kFloat);
}

at::Tensor sincos_3d(int64_t t, int64_t h, int64_t w, int64_t dim, double temperature) {
  TORCH_CHECK(t > 0 && h > 0 && w > 0 && dim >= 6, "sincos_3d: bad grid ", t, "x", h, "x", w, " or dim ", dim);
  const int64_t c = 2 * (dim / 6);
  const auto opts = at::TensorOptions().dtype(at::kDouble);
  const auto grid = at::meshgrid({at::arange(t, opts), at::arange(h, opts), at::arange(w, opts)}, "ij");
  at::Tensor out = at::zeros({t * h * w, dim}, opts);
  for (int axis = 0; axis < 3; ++axis) {
    out.narrow(1, axis * c, c).copy_(interleaved_axis(grid[axis].reshape({-1}), c, temperature));
  }
  return out.to(at::kFloat);
}

}  // namespace egom2p::models
