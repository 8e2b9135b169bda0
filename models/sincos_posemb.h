#pragma once
// Fixed sin-cos positional embeddings (design.md §8), temperature 1e4.

#include <ATen/core/Tensor.h>

#include <cstdint>

namespace egom2p::models {

/// 1D, for gaze/cam tokens: [sin(p w) | cos(p w)], w_k = T^(-k / (dim/2)). -> [n, dim] float.
/// dim must be even.
at::Tensor sincos_1d(int64_t n, int64_t dim, double temperature = 1e4);

/// 3D, for video tokens on a t x h x w grid: c = 2 * (dim / 6) channels per axis with
/// f_k = T^(-2k / c), sin/cos interleaved per axis, axes concatenated t, h, w, the remaining
/// dim - 3c channels zero. Positions in row-major (t, h, w) order. -> [t*h*w, dim] float.
at::Tensor sincos_3d(int64_t t, int64_t h, int64_t w, int64_t dim, double temperature = 1e4);

}  // namespace egom2p::models
