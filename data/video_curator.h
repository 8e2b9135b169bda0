#pragma once
// The curation of a frame stream, shared by the video modalities: frame times, the resize + centre
// crop onto the clip size (intrinsics and normalized points follow it), and the clip's frames
// nearest the clip frame times, each decoded once however many overlapping clips use it.

#include "data/frame_source.h"
#include "data/standardize.h"
#include "framework/modality/modality.h"
#include "framework/modality/stream_curator.h"

#include <memory>
#include <string>
#include <vector>

namespace egom2p::data {

class VideoCurator : public StreamCurator {
 public:
  /// `layout`: how frames decode (RGB8 colour, 16-bit depth). `nearest`: resized by nearest
  /// neighbour (depth: never mixes a valid and an invalid pixel); otherwise anti-aliased and, for
  /// a video file, resized while decoding. `to_metric` runs on each frame before the resize.
  VideoCurator(std::string name, const FrameStream& stream, PixelLayout layout, const VideoFormat& format,
               double max_frame_error_s, bool nearest, FrameSource::Transform to_metric = {});

  std::vector<double> times() const override { return source_->times(); }
  void prepare(const std::vector<double>& clip_starts) override;
  bool maps_image() const override { return true; }
  Eigen::Vector2d clip_point(const Eigen::Vector2d& normalized) const override {
    return crop_.apply_normalized(normalized);
  }
  PinholeIntrinsics clip_intrinsics(const PinholeIntrinsics& recording) const override;

 protected:
  /// The clip's frames (resized and cropped) nearest its frame times; WindowUnusable when one
  /// is further than max_frame_error_s from its time.
  std::vector<cv::Mat> clip_frames(double start);
  const VideoFormat& format() const { return format_; }

 private:
  std::vector<double> frame_times(double start) const;

  std::string name_;
  VideoFormat format_;
  double max_error_s_;
  CropResize crop_;
  std::unique_ptr<FrameSource> source_;
};

}  // namespace egom2p::data
