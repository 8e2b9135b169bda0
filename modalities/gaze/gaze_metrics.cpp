#include "modalities/gaze/gaze_metrics.h"

#include "framework/error.h"

#include <ATen/ATen.h>

namespace egom2p::gaze {

double mse(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid) {
  EGOM2P_CHECK(pred.sizes() == gt.sizes() && pred.size(-1) == 2, DataError,
               "gaze mse: prediction and ground truth must both be [..., frames, 2]");
  EGOM2P_CHECK(valid.sizes() == pred.sizes().slice(0, pred.dim() - 1), DataError,
               "gaze mse: valid must be [..., frames]");
  const at::Tensor m = valid.to(at::kDouble).unsqueeze(-1);
  const double n = m.sum().item<double>() * 2;
  EGOM2P_CHECK(n > 0, DataError, "gaze mse: no valid frame");
  // Invalid entries may hold NaN: zero them before they meet the mask.
  const at::Tensor diff = at::where(m.expand_as(pred) > 0, pred.to(at::kDouble) - gt.to(at::kDouble),
                                    at::zeros({}, at::kDouble));
  return (diff * diff * m).sum().item<double>() / n;
}

}  // namespace egom2p::gaze
