#pragma once
// Structural similarity as scikit-image computes it with gaussian_weights=True (design.md §11):
// Gaussian window sigma 1.5 with 11 taps, sample covariances (N / (N - 1), N = 121),
// C1 = (0.01 R)^2, C2 = (0.03 R)^2, the mean taken over pixels at least 5 from the border (where
// the window fits, which is why no padding mode matters). Differentiable: the video tokenizer
// trains on 1 - SSIM, and the rgb plugin's metric reports it.

#include <ATen/core/Tensor.h>

namespace egom2p::models {

/// a, b: [N, C, H, W] (H, W >= 11), values on a scale of `data_range`. Returns [N]: the mean
/// SSIM over channels and window positions of each image.
at::Tensor ssim(const at::Tensor& a, const at::Tensor& b, double data_range);

}  // namespace egom2p::models
