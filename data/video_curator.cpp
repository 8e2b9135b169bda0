#include "data/video_curator.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

namespace egom2p::data {
namespace {
constexpr double kEps = 1e-6;
}  // namespace

VideoCurator::VideoCurator(std::string name, const FrameStream& stream, PixelLayout layout, const VideoFormat& format,
                           double max_frame_error_s, bool nearest, FrameSource::Transform to_metric)
    : name_(std::move(name)), format_(format), max_error_s_(max_frame_error_s) {
  const cv::Size size = frame_size(stream, layout);
  crop_ = CropResize::plan(size.width, size.height, format.width, format.height);
  source_ = std::make_unique<FrameSource>(stream, layout, [c = crop_, nearest, to_metric](const cv::Mat& m) {
    return c.apply(to_metric ? to_metric(m) : m, nearest);
  });
  if (!nearest && !to_metric)  // a video file resizes while decoding; the crop is what is left
    source_->decode_at(crop_.resized_width(), crop_.resized_height(),
                       [c = crop_](const cv::Mat& m) { return c.crop(m); });
}

std::vector<double> VideoCurator::frame_times(double start) const {
  return clip_times(start, format_.num_frames, format_.fps);
}

void VideoCurator::prepare(const std::vector<double>& clip_starts) {
  std::set<int64_t> needed;
  for (double start : clip_starts)
    for (int64_t i : nearest_indices(source_->times(), frame_times(start))) needed.insert(i);
  source_->set_needed(std::move(needed));
}

std::vector<cv::Mat> VideoCurator::clip_frames(double start) {
  const std::vector<double> targets = frame_times(start);
  const std::vector<int64_t> indices = nearest_indices(source_->times(), targets);
  for (size_t j = 0; j < targets.size(); ++j) {
    const double error = std::abs(source_->times()[static_cast<size_t>(indices[j])] - targets[j]);
    if (error > max_error_s_ + kEps)
      throw WindowUnusable(
          fmt::format("no frame near t = {:.3f} s (nearest {:.3f} s away, at most {:.3f} s): too sparse", targets[j],
                      error, max_error_s_));
  }
  std::vector<cv::Mat> frames;
  for (int64_t i : indices) frames.push_back(source_->get(i));
  source_->release_before(indices.front());
  return frames;
}

PinholeIntrinsics VideoCurator::clip_intrinsics(const PinholeIntrinsics& recording) const {
  // Intrinsics are given for their own image size; first brought to the stream's.
  PinholeIntrinsics k = recording;
  if (k.width != crop_.src_width || k.height != crop_.src_height) {
    const double sx = static_cast<double>(crop_.src_width) / k.width,
                 sy = static_cast<double>(crop_.src_height) / k.height;
    k = {k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5, (k.cy + 0.5) * sy - 0.5, crop_.src_width, crop_.src_height};
  }
  return crop_.apply(k);
}

}  // namespace egom2p::data
