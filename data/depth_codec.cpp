#include "data/depth_codec.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>

#include <cmath>
#include <limits>

namespace egom2p::data {

DepthNormalization inverse_depth_range(const std::vector<cv::Mat>& inverse_depth) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const cv::Mat& m : inverse_depth) {
    EGOM2P_CHECK(m.type() == CV_32FC1, DataError, "inverse depth must be CV_32FC1");
    for (int r = 0; r < m.rows; ++r) {
      const float* p = m.ptr<float>(r);
      for (int c = 0; c < m.cols; ++c)
        if (std::isfinite(p[c]) && p[c] > 0) {
          lo = std::min(lo, static_cast<double>(p[c]));
          hi = std::max(hi, static_cast<double>(p[c]));
        }
    }
  }
  EGOM2P_CHECK(std::isfinite(lo), DataError, "no valid depth pixel in the clip");
  return {lo, hi};
}

cv::Mat encode_inverse_depth(const cv::Mat& inverse_depth, const DepthNormalization& range) {
  EGOM2P_CHECK(inverse_depth.type() == CV_32FC1, DataError, "inverse depth must be CV_32FC1");
  const double span = range.inv_max - range.inv_min;
  cv::Mat codes(inverse_depth.size(), CV_16UC1);
  for (int r = 0; r < codes.rows; ++r) {
    const float* in = inverse_depth.ptr<float>(r);
    uint16_t* out = codes.ptr<uint16_t>(r);
    for (int c = 0; c < codes.cols; ++c) {
      const float v = in[c];
      if (!(std::isfinite(v) && v > 0)) {
        out[c] = 0;
        continue;
      }
      const double u = span > 0 ? (v - range.inv_min) / span : 0.0;
      out[c] = code_from_normalized(2 * u - 1);
    }
  }
  return codes;
}

cv::Mat decode_inverse_depth(const cv::Mat& codes, const DepthNormalization& range) {
  EGOM2P_CHECK(codes.type() == CV_16UC1, DataError, "depth codes must be CV_16UC1");
  cv::Mat inv(codes.size(), CV_32FC1);
  const double span = range.inv_max - range.inv_min;
  for (int r = 0; r < codes.rows; ++r) {
    const uint16_t* in = codes.ptr<uint16_t>(r);
    float* out = inv.ptr<float>(r);
    for (int c = 0; c < codes.cols; ++c)
      out[c] = in[c] == 0 ? 0.0f : static_cast<float>(range.inv_min + (in[c] - 1) / kDepthCodeSpan * span);
  }
  return inv;
}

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

}  // namespace egom2p::data
