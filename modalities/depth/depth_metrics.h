#pragma once
// Video-depth metrics (design.md §11, as DepthCrafter's benchmark/eval/eval.py computes them):
// the prediction p is a relative disparity, clipped to >= 1e-3; one least-squares scale and shift
// per sequence maps it onto the ground truth's disparity (1 / depth) over the valid pixels (1e-3 <
// gt < max depth); depth d = 1 / max(s p + t, 1e-3), clipped to [1e-3, max depth]; AbsRel =
// mean |d - g| / g and delta<1.25 = mean(max(d / g, g / d) < 1.25), per frame, then averaged
// over frames. Public functions for tests, `egom2p metrics depth` and evaluation.

#include "data/depth_codec.h"

#include <ATen/core/Tensor.h>

#include <limits>
#include <string>

namespace egom2p::depth {

using data::fit_disparity_scale_shift;  // data/depth_codec.h
using data::ScaleShift;

struct DepthErrors {
  double abs_rel = 0, delta1 = 0;  // delta1: fraction in [0, 1]
  int64_t frames = 0;              // frames with valid pixels (the average's count)
  ScaleShift alignment;
};

/// One sequence: disparity, gt_depth [T, ...] (metres), gt validity `valid` (undefined: all),
/// plus the range rule 1e-3 < gt < max_depth.
DepthErrors sequence_depth_errors(const at::Tensor& disparity, const at::Tensor& gt_depth, const at::Tensor& valid,
                                  double max_depth = std::numeric_limits<double>::infinity());

/// What a predicted array holds: a relative disparity (DepthCrafter's, Depth Anything's) or a
/// relative depth (turned into disparity 1 / d where d > 0, as DepthCrafter's depth2disparity).
enum class PredictionSpace { kDisparity, kDepth };
/// "disparity" | "depth"; UsageError otherwise.
PredictionSpace parse_prediction_space(const std::string& name);

/// Depth-benchmark arrays: gt [T, H, W] (or [T, 1, H, W]) metric depth with 0 = invalid, the
/// prediction of the same shape in `space`. DataError naming both sources for other shapes, or
/// when no pixel is valid.
DepthErrors array_depth_errors(const at::Tensor& gt_depth, const at::Tensor& prediction, PredictionSpace space,
                               double max_depth, const std::string& gt_name, const std::string& pred_name);

/// array_depth_errors of two .npy / .npz files (read_array_file).
DepthErrors depth_file_errors(const std::string& gt_path, const std::string& pred_path, PredictionSpace space,
                              double max_depth);

}  // namespace egom2p::depth
