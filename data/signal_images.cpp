#include "data/signal_images.h"

#include "framework/runtime/error.h"

#include <ATen/ATen.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace egom2p::data {

cv::Mat rgb_image(const at::Tensor& frame) {
  EGOM2P_CHECK(frame.dim() == 3 && frame.size(0) == 3, DataError, "rgb image: expected [3, H, W], got {} dims",
               frame.dim());
  const at::Tensor hwc =
      ((frame.to(at::kFloat) + 1) * 127.5).round().clamp(0, 255).to(at::kByte).permute({1, 2, 0}).contiguous();
  return cv::Mat(static_cast<int>(hwc.size(0)), static_cast<int>(hwc.size(1)), CV_8UC3, hwc.data_ptr<uint8_t>())
      .clone();
}

cv::Mat depth_colour_image(const at::Tensor& frame, const at::Tensor& valid) {
  const at::Tensor g = ((frame.to(at::kFloat).squeeze(0) + 1) * 127.5).round().clamp(0, 255).to(at::kByte).contiguous();
  cv::Mat gray(static_cast<int>(g.size(0)), static_cast<int>(g.size(1)), CV_8UC1, g.data_ptr<uint8_t>());
  cv::Mat bgr, rgb;
  cv::applyColorMap(gray, bgr, cv::COLORMAP_TURBO);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (valid.defined()) {
    const at::Tensor v = valid.to(at::kByte).squeeze(0).contiguous();
    cv::Mat mask(static_cast<int>(v.size(0)), static_cast<int>(v.size(1)), CV_8UC1, v.data_ptr<uint8_t>());
    cv::Mat out = cv::Mat::zeros(rgb.size(), rgb.type());
    rgb.copyTo(out, mask);
    return out;
  }
  return rgb;
}

cv::Mat gray16_image(const at::Tensor& frame) {
  const at::Tensor g =
      ((frame.to(at::kDouble).squeeze(0) + 1) * 32767.5).round().clamp(0, 65535).to(at::kInt).contiguous();
  cv::Mat out(static_cast<int>(g.size(0)), static_cast<int>(g.size(1)), CV_16UC1);
  const int32_t* p = g.data_ptr<int32_t>();
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<uint16_t>(r, c) = static_cast<uint16_t>(p[r * out.cols + c]);
  return out;
}

std::string png_bytes(const cv::Mat& image) {
  std::vector<uint8_t> buffer;
  EGOM2P_CHECK(cv::imencode(".png", image, buffer), DataError, "PNG encoding of a {}x{} image failed", image.cols,
               image.rows);
  return std::string(buffer.begin(), buffer.end());
}

int64_t frame_at(double t, double fps, int64_t frames) {
  return std::clamp<int64_t>(static_cast<int64_t>(std::llround(t * fps)), 0, std::max<int64_t>(0, frames - 1));
}

void draw_point(cv::Mat& image, double x, double y, const cv::Scalar& colour) {
  const cv::Point p(static_cast<int>(std::lround(x * image.cols)), static_cast<int>(std::lround(y * image.rows)));
  const int r = std::max(3, image.cols / 40);
  cv::circle(image, p, r + 2, cv::Scalar(20, 20, 20), cv::FILLED, cv::LINE_AA);
  cv::circle(image, p, r, colour, cv::FILLED, cv::LINE_AA);
}

void draw_path_inset(cv::Mat& image, const std::vector<cv::Point2d>& path, int64_t current) {
  if (path.empty()) return;
  const int side = std::max(24, std::min(image.cols, image.rows) / 3), margin = 4;
  const cv::Rect box(image.cols - side - margin, image.rows - side - margin, side, side);
  cv::Mat roi = image(box);
  roi *= 0.35;  // a dark backdrop
  double lo_x = std::numeric_limits<double>::max(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (const auto& p : path) {
    lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x), lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  }
  const double extent = std::max({hi_x - lo_x, hi_y - lo_y, 1e-6});
  auto to_px = [&](const cv::Point2d& p) {
    const double u = (p.x - (lo_x + hi_x) / 2) / extent, v = (p.y - (lo_y + hi_y) / 2) / extent;
    return cv::Point(static_cast<int>(side / 2 + u * (side - 8)), static_cast<int>(side / 2 - v * (side - 8)));
  };
  for (size_t i = 1; i < path.size(); ++i)
    cv::line(roi, to_px(path[i - 1]), to_px(path[i]), cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
  const auto c = path[static_cast<size_t>(std::clamp<int64_t>(current, 0, static_cast<int64_t>(path.size()) - 1))];
  cv::circle(roi, to_px(c), 3, cv::Scalar(255, 60, 60), cv::FILLED, cv::LINE_AA);
}

}  // namespace egom2p::data
