#pragma once
// Gaze metrics (DESIGN 11): MSE of 2D points normalized to [0, 1] over valid frames.

#include <ATen/core/Tensor.h>

namespace egom2p::gaze {

/// mean over valid frames of ((x - x^)^2 + (y - y^)^2) / 2 — the MSE of the normalized
/// coordinates. pred, gt: [..., frames, 2]; valid: [..., frames] (bool). DataError when no frame
/// is valid or the shapes differ.
double mse(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid);

}  // namespace egom2p::gaze
