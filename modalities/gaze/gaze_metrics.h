#pragma once
// Gaze metrics (design.md §11): MSE of 2D points normalized to [0, 1] over valid frames.

#include <ATen/core/Tensor.h>

#include <cstdint>

namespace egom2p::gaze {

/// mean over valid frames of ((x - x^)^2 + (y - y^)^2) / 2 — the MSE of the normalized
/// coordinates. pred, gt: [..., frames, 2]; valid: [..., frames] (bool). DataError when no frame
/// is valid or the shapes differ.
double mse(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid);

/// The same mean over valid frames of one coordinate's squared error (axis 0: x, 1: y), so that
/// mse = (mse_axis(0) + mse_axis(1)) / 2. It says where an estimate loses: gaze spreads far wider
/// across the image than up and down it, so x dominates the MSE.
double mse_axis(const at::Tensor& pred, const at::Tensor& gt, const at::Tensor& valid, int64_t axis);

}  // namespace egom2p::gaze
