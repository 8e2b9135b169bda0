#include "modalities/depth/depth_metrics.h"

#include "framework/io/npy_file.h"
#include "framework/runtime/error.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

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

PredictionSpace parse_prediction_space(const std::string& name) {
  if (name == "disparity") return PredictionSpace::kDisparity;
  if (name == "depth") return PredictionSpace::kDepth;
  throw UsageError(fmt::format("prediction space '{}': expected disparity or depth", name));
}

namespace {
/// [T, 1, H, W] -> [T, H, W]; DataError unless the result is [T, H, W].
at::Tensor frames_of(const at::Tensor& a, const std::string& name) {
  const at::Tensor f = a.dim() == 4 && a.size(1) == 1 ? a.squeeze(1) : a;
  EGOM2P_CHECK(f.dim() == 3, DataError, "{}: a depth array is [T, H, W] or [T, 1, H, W], got {}", name,
               fmt::join(a.sizes(), " x "));
  EGOM2P_CHECK(!f.is_complex() && f.scalar_type() != at::kBool, DataError, "{}: a depth array holds numbers, got {}",
               name, c10::toString(f.scalar_type()));
  return f.to(at::kDouble);
}
}  // namespace

DepthErrors array_depth_errors(const at::Tensor& gt_depth, const at::Tensor& prediction, PredictionSpace space,
                               double max_depth, const std::string& gt_name, const std::string& pred_name) {
  const at::Tensor g = frames_of(gt_depth, gt_name);
  at::Tensor p = frames_of(prediction, pred_name);
  EGOM2P_CHECK(g.sizes() == p.sizes(), DataError, "{} is {} but {} is {}: the arrays must have one shape", gt_name,
               fmt::join(g.sizes(), " x "), pred_name, fmt::join(p.sizes(), " x "));
  EGOM2P_CHECK(g.isfinite().all().item<bool>(), DataError, "{}: the ground truth has a non-finite value", gt_name);
  EGOM2P_CHECK(p.isfinite().all().item<bool>(), DataError, "{}: the prediction has a non-finite value", pred_name);
  if (space == PredictionSpace::kDepth) p = at::where(p.gt(0), p.reciprocal(), at::zeros_like(p));
  const at::Tensor valid = g.gt(1e-3).logical_and(g.lt(max_depth));
  EGOM2P_CHECK(valid.any().item<bool>(), DataError, "{}: no pixel has a depth in (1e-3, {}) m", gt_name, max_depth);
  return sequence_depth_errors(p, g, at::Tensor(), max_depth);
}

DepthErrors depth_file_errors(const std::string& gt_path, const std::string& pred_path, PredictionSpace space,
                              double max_depth) {
  const at::Tensor gt = read_array_file(gt_path);  // first: its errors are the ones to see first
  const at::Tensor prediction = read_array_file(pred_path);
  return array_depth_errors(gt, prediction, space, max_depth, gt_path, pred_path);
}

}  // namespace egom2p::depth
