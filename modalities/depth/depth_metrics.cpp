#include "modalities/depth/depth_metrics.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

namespace egom2p::depth {

DepthErrors sequence_depth_errors(const at::Tensor& disparity, const at::Tensor& gt_depth, const at::Tensor& valid,
                                  double max_depth) {
  EGOM2P_CHECK(disparity.sizes() == gt_depth.sizes() && disparity.dim() >= 2, DataError,
               "depth metrics: prediction and ground truth must be [T, ...] of one shape");
  const at::Tensor g = gt_depth.to(at::kDouble);
  at::Tensor m = g.gt(1e-3).logical_and(g.lt(max_depth));
  if (valid.defined()) m = m.logical_and(valid.to(at::kBool).expand_as(g));
  DepthErrors e;
  const at::Tensor p = disparity.to(at::kDouble).clamp_min(1e-3);
  e.alignment = fit_disparity_scale_shift(p, g, m);
  // A pixel whose aligned disparity is near 0 counts at the maximum depth, not hundreds of metres.
  const at::Tensor d = (p * e.alignment.scale + e.alignment.shift).clamp_min(1e-3).reciprocal().clamp(1e-3, max_depth);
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
