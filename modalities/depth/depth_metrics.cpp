#include "modalities/depth/depth_metrics.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

namespace egom2p::depth {

ScaleShift fit_disparity_scale_shift(const at::Tensor& disparity, const at::Tensor& gt_depth, const at::Tensor& valid) {
  const at::Tensor m = valid.to(at::kBool).expand_as(gt_depth);
  const at::Tensor p = disparity.to(at::kDouble).masked_select(m);
  const at::Tensor y = gt_depth.to(at::kDouble).masked_select(m).reciprocal();
  EGOM2P_CHECK(p.numel() >= 2, DataError, "depth metrics: {} valid pixels, need at least 2", p.numel());
  // Normal equations of min sum (s p + t - y)^2, centred for stability.
  const double pm = p.mean().item<double>(), ym = y.mean().item<double>();
  const at::Tensor pc = p - pm;
  const double var = (pc * pc).sum().item<double>();
  // A constant prediction can only be shifted: the minimum-norm least-squares solution (s = 0,
  // t = mean 1 / gt) is the best constant, which is how the per-clip mean-depth baseline is judged.
  if (var <= 1e-18 * static_cast<double>(p.numel())) return {0.0, ym};
  const double s = (pc * (y - ym)).sum().item<double>() / var;
  return {s, ym - s * pm};
}

DepthErrors sequence_depth_errors(const at::Tensor& disparity, const at::Tensor& gt_depth, const at::Tensor& valid,
                                  double max_depth) {
  EGOM2P_CHECK(disparity.sizes() == gt_depth.sizes() && disparity.dim() >= 2, DataError,
               "depth metrics: prediction and ground truth must be [T, ...] of one shape");
  const at::Tensor g = gt_depth.to(at::kDouble);
  at::Tensor m = g.gt(1e-3).logical_and(g.lt(max_depth));
  if (valid.defined()) m = m.logical_and(valid.to(at::kBool).expand_as(g));
  DepthErrors e;
  e.alignment = fit_disparity_scale_shift(disparity, g, m);
  const at::Tensor d = (disparity.to(at::kDouble) * e.alignment.scale + e.alignment.shift).clamp_min(1e-3).reciprocal();
  const at::Tensor safe_g = at::where(m, g, at::ones_like(g));
  const at::Tensor rel = ((d - safe_g).abs() / safe_g).masked_fill(m.logical_not(), 0);
  const at::Tensor within = at::max(d / safe_g, safe_g / d).lt(1.25).logical_and(m);
  const int64_t t = g.size(0);
  const at::Tensor count = m.reshape({t, -1}).sum(1).to(at::kDouble);
  const at::Tensor has = count.gt(0);
  e.frames = has.sum().item<int64_t>();
  const at::Tensor n = count.clamp_min(1);
  e.abs_rel = (rel.reshape({t, -1}).sum(1) / n).masked_select(has).mean().item<double>();
  e.delta1 = (within.reshape({t, -1}).sum(1).to(at::kDouble) / n).masked_select(has).mean().item<double>();
  return e;
}

}  // namespace egom2p::depth
