#include "modalities/rgb/rgb_metrics.h"

#include "framework/runtime/error.h"
#include "models/ssim.h"

#include <ATen/ATen.h>

namespace egom2p::rgb {

VideoErrors video_errors(const at::Tensor& prediction, const at::Tensor& ground_truth) {
  EGOM2P_CHECK(prediction.dim() == 4 && prediction.sizes() == ground_truth.sizes(), DataError,
               "rgb metrics: prediction and ground truth must be [T, C, H, W] of one shape");
  auto to_255 = [](const at::Tensor& x) { return ((x.to(at::kFloat) + 1) * 127.5).clamp(0, 255); };
  const at::Tensor p = to_255(prediction), g = to_255(ground_truth);
  const at::Tensor mse = (p - g).pow(2).reshape({p.size(0), -1}).mean(1);
  const at::Tensor psnr = (20 * at::log10(255 / mse.sqrt())).clamp_max(100);
  VideoErrors e;
  e.psnr = psnr.mean().item<double>();
  e.ssim = models::ssim(p, g, 255.0).mean().item<double>();
  return e;
}

}  // namespace egom2p::rgb
