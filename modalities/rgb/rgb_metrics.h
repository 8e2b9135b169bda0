#pragma once
// Video-synthesis metrics (design.md §11): PSNR = 20 log10(255 / sqrt(mse)) and scikit-image's
// Gaussian SSIM (models/ssim.h), per frame on the 0..255 scale, in float, then averaged.
// Frames are the rgb signal's [-1, 1] values (mapped by (x + 1) * 127.5, clamped).

#include <ATen/core/Tensor.h>

namespace egom2p::rgb {

struct VideoErrors {
  double psnr = 0, ssim = 0;
};

/// prediction, ground_truth: [T, C, H, W] in [-1, 1]. A frame identical to its ground truth
/// has infinite PSNR; it is counted as 100 dB so that an average stays finite.
VideoErrors video_errors(const at::Tensor& prediction, const at::Tensor& ground_truth);

}  // namespace egom2p::rgb
