#include "modalities/gaze/gaze_metrics.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

#include <utility>

namespace egom2p::gaze {
namespace {

// Per valid frame and coordinate, the squared error ([..., frames, 2], 0 on invalid frames), and
// the count of valid frames.
std::pair<at::Tensor, double> squared_errors(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid) {
  EGOM2P_CHECK(pred.sizes() == gt.sizes() && pred.size(-1) == 2, DataError,
               "gaze mse: prediction and ground truth must both be [..., frames, 2]");
  EGOM2P_CHECK(valid.sizes() == pred.sizes().slice(0, pred.dim() - 1), DataError,
               "gaze mse: valid must be [..., frames]");
  const at::Tensor m = valid.to(at::kDouble).unsqueeze(-1);
  const double frames = m.sum().item<double>();
  EGOM2P_CHECK(frames > 0, DataError, "gaze mse: no valid frame");
  // Invalid entries may hold NaN: zero them before they meet the mask.
  const at::Tensor diff =
      at::where(m.expand_as(pred) > 0, pred.to(at::kDouble) - gt.to(at::kDouble), at::zeros({}, at::kDouble));
  return {diff * diff * m, frames};
}

}  // namespace

double mse(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid) {
  const auto [squared, frames] = squared_errors(pred, gt, valid);
  return squared.sum().item<double>() / (2 * frames);
}

double mse_axis(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid, int64_t axis) {
  EGOM2P_CHECK(axis == 0 || axis == 1, DataError, "gaze mse: axis must be 0 (x) or 1 (y), got {}", axis);
  const auto [squared, frames] = squared_errors(pred, gt, valid);
  return squared.select(-1, axis).sum().item<double>() / frames;
}

}  // namespace egom2p::gaze
