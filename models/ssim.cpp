#include "models/ssim.h"

#include "framework/runtime/error.h"
#include "framework/training/autocast_scope.h"

#include <ATen/ATen.h>

#include <cmath>

namespace egom2p::models {
namespace {

// scipy.ndimage.gaussian_filter's kernel: radius int(truncate * sigma + 0.5) = 5, normalized.
at::Tensor gaussian_taps(const at::TensorOptions& options) {
  constexpr double kSigma = 1.5;
  constexpr int kRadius = 5;
  std::vector<double> w;
  double sum = 0;
  for (int i = -kRadius; i <= kRadius; ++i) sum += w.emplace_back(std::exp(-0.5 * i * i / (kSigma * kSigma)));
  for (double& x : w) x /= sum;
  return at::tensor(w, at::kDouble).to(options);
}

// Separable valid filtering of [N*C, 1, H, W] with the 11-tap window.
at::Tensor window_mean(const at::Tensor& x, const at::Tensor& taps) {
  const at::Tensor row = at::conv2d(x, taps.view({1, 1, 1, -1}));
  return at::conv2d(row, taps.view({1, 1, -1, 1}));
}

}  // namespace

at::Tensor ssim(const at::Tensor& a, const at::Tensor& b, double data_range) {
  EGOM2P_CHECK(a.dim() == 4 && a.sizes() == b.sizes(), DataError, "ssim: expected two [N, C, H, W] images of one size");
  EGOM2P_CHECK(a.size(2) >= 11 && a.size(3) >= 11, DataError, "ssim: images must be at least 11x11, not {}x{}",
               a.size(3), a.size(2));
  // fp32 always, also inside a bf16 autocast: the variances are differences of window means,
  // which bf16 cancels to noise (a bf16 tokenizer training diverged to SSIM = inf).
  AutocastScope fp32(false);
  const at::ScalarType dtype = at::promote_types(at::promote_types(a.scalar_type(), b.scalar_type()), at::kFloat);
  const int64_t n = a.size(0), c = a.size(1);
  const at::Tensor x = a.to(dtype).reshape({n * c, 1, a.size(2), a.size(3)});
  const at::Tensor y = b.to(dtype).reshape({n * c, 1, b.size(2), b.size(3)});
  const at::Tensor taps = gaussian_taps(x.options());
  const at::Tensor ux = window_mean(x, taps), uy = window_mean(y, taps);
  const double cov_norm = 121.0 / 120.0;  // sample covariance over the 11 x 11 window
  const at::Tensor vx = cov_norm * (window_mean(x * x, taps) - ux * ux);
  const at::Tensor vy = cov_norm * (window_mean(y * y, taps) - uy * uy);
  const at::Tensor vxy = cov_norm * (window_mean(x * y, taps) - ux * uy);
  const double c1 = std::pow(0.01 * data_range, 2), c2 = std::pow(0.03 * data_range, 2);
  const at::Tensor s = ((2 * ux * uy + c1) * (2 * vxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2));
  return s.reshape({n, c, -1}).mean({1, 2});
}

}  // namespace egom2p::models
