#pragma once
// Pictures of clip signals for visualizations and exported files: rgb frames as RGB8, depth as
// a colour map or 16-bit gray, PNG bytes, and small drawings (a gaze dot, a trajectory inset).

#include <ATen/core/Tensor.h>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::data {

/// [3, H, W] in [-1, 1] -> RGB8.
cv::Mat rgb_image(const at::Tensor& frame);
/// [1, H, W] normalized inverse depth in [-1, 1] -> RGB8 (turbo: near is warm, far is cool);
/// `valid` ([1, H, W] or undefined) pixels outside it are black.
cv::Mat depth_colour_image(const at::Tensor& frame, const at::Tensor& valid = {});
/// [1, H, W] in [-1, 1] -> CV_16UC1, -1 -> 0 and 1 -> 65535.
cv::Mat gray16_image(const at::Tensor& frame);
/// PNG bytes of an image (DataError when OpenCV cannot encode it).
std::string png_bytes(const cv::Mat& image);
/// The frame of a clip sampled at `fps` nearest to time t, clamped to [0, frames).
int64_t frame_at(double t, double fps, int64_t frames);
/// A filled dot with a dark rim at normalized (x, y) of an RGB8 image.
void draw_point(cv::Mat& image, double x, double y, const cv::Scalar& colour);
/// A top-down inset (x right, z up) of a path of 2D points in the lower-right corner, the point
/// at index `current` marked.
void draw_path_inset(cv::Mat& image, const std::vector<cv::Point2d>& path, int64_t current);

}  // namespace egom2p::data
