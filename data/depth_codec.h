#pragma once
// The 16-bit code of depth.mkv: 0 = invalid; v in 1..65535 encodes inverse depth
// inv = inv_min + (v - 1) / 65534 * (inv_max - inv_min), with [inv_min, inv_max] the clip's
// range of valid inverse depth (1/m). The normalized signal is x = 2 (v - 1) / 65534 - 1.

#include <ATen/core/Tensor.h>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace egom2p::data {

inline constexpr double kDepthCodeSpan = 65534.0;

/// Per-clip inverse-depth range (1/m) that depth.mkv's 16-bit codes span.
struct DepthNormalization {
  double inv_min = 0;
  double inv_max = 0;
};

/// Range of the valid (finite, > 0) values of inverse-depth frames (CV_32FC1, 0 = invalid);
/// DataError when no pixel of the clip is valid.
DepthNormalization inverse_depth_range(const std::vector<cv::Mat>& inverse_depth);

/// Inverse depth (CV_32FC1, 1/m, 0 or non-finite = invalid) -> codes (CV_16UC1).
cv::Mat encode_inverse_depth(const cv::Mat& inverse_depth, const DepthNormalization& range);
/// Codes -> inverse depth in 1/m (CV_32FC1, 0 where invalid).
cv::Mat decode_inverse_depth(const cv::Mat& codes, const DepthNormalization& range);

/// Normalized x in [-1, 1] <-> code (x outside is clamped).
inline uint16_t code_from_normalized(double x) {
  const double u = (x < -1 ? -1 : x > 1 ? 1 : x);
  return static_cast<uint16_t>(1 + static_cast<int64_t>((u + 1) / 2 * kDepthCodeSpan + 0.5));
}
inline double normalized_from_code(uint16_t v) { return 2.0 * (v - 1) / kDepthCodeSpan - 1.0; }

/// One least-squares scale and shift of a relative disparity onto a ground truth's (video-depth
/// metrics, design.md §11, and reconstruct's metric fit).
struct ScaleShift {
  double scale = 1, shift = 0;
};

/// Least-squares s, t of s * disparity + t ~= 1 / gt_depth over `valid` ([T, ...] each).
/// DataError when fewer than 2 pixels are valid. A disparity constant on them gets s = 0 and
/// t = mean(1 / gt) (the minimum-norm solution: the best constant).
ScaleShift fit_disparity_scale_shift(const at::Tensor& disparity, const at::Tensor& gt_depth, const at::Tensor& valid);

}  // namespace egom2p::data
