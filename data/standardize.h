#pragma once
// The standardization steps of curation (design.md §4.2), each a function tested on its own:
// resampling streams to the clip time base, resize + centre crop with intrinsics updated,
// depth -> inverse depth, Kinect hole filling and denoising, gaze rays -> 2D points.

#include "framework/modality/dataset_adapter.h"
#include "framework/modality/intrinsics.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace egom2p::data {

// ---- time base -------------------------------------------------------------------------

/// DataError naming `what` and the index when `t` is not finite or not strictly increasing (with
/// `allow_repeats`: when it decreases).
void check_increasing(const std::vector<double>& t, const std::string& what, bool allow_repeats = false);

/// Poses at `targets` (inside the stream's span): translation linear, rotation slerp between
/// the two bracketing samples. DataError naming the time when a target is outside the span or
/// the bracketing samples are more than `max_gap_s` apart (a hole in the trajectory).
std::vector<Eigen::Matrix4d> resample_poses(const PoseStream& poses, const std::vector<double>& targets,
                                            double max_gap_s, const std::string& what);

/// Gaze at `targets`: linear between bracketing valid samples at most `max_gap_s` apart;
/// otherwise the nearest sample's point, marked invalid (locate_sample). Targets outside the
/// span are NaN and invalid.
PointStream resample_points(const PointStream& gaze, const std::vector<double>& targets, double max_gap_s);

// ---- image geometry --------------------------------------------------------------------

/// Resize so the image covers width x height (scale = max of the two ratios), then crop the
/// centre. Pixel centres follow OpenCV: u' = (u + 0.5) s - 0.5 - crop_x.
struct CropResize {
  int64_t src_width = 0, src_height = 0;
  int64_t dst_width = 0, dst_height = 0;
  double scale = 1;
  double crop_x = 0, crop_y = 0;  // in resized pixels

  static CropResize plan(int64_t src_width, int64_t src_height, int64_t dst_width, int64_t dst_height);
  /// INTER_AREA when shrinking colour (anti-aliased), INTER_NEAREST for depth (never mixes a
  /// valid and an invalid pixel).
  cv::Mat apply(const cv::Mat& image, bool nearest) const;
  PinholeIntrinsics apply(const PinholeIntrinsics& k) const;
  /// Size after the resize, before the crop.
  int64_t resized_width() const;
  int64_t resized_height() const;
  /// The crop alone, of an image already resized to resized_width() x resized_height().
  cv::Mat crop(const cv::Mat& resized) const;
  /// A normalized image point (x = (u + 0.5) / width) of the source -> of the output.
  Eigen::Vector2d apply_normalized(const Eigen::Vector2d& p) const;
};

// ---- depth -----------------------------------------------------------------------------

/// Stored depth (CV_16UC1) / depth_scale -> metres (CV_32FC1); 0 stays 0 (invalid). DataError
/// naming `what` for any other pixel type (an 8-bit PNG is not depth).
cv::Mat depth_to_metres(const cv::Mat& stored, double depth_scale, const std::string& what);

/// 1 / metres where the depth is finite and in (min_m, max_m]; 0 elsewhere (CV_32FC1).
cv::Mat inverse_depth(const cv::Mat& metres, double min_m, double max_m);

/// Kinect-style cleaning (paper, Data Curation): holes (0) closed by a morphological closing,
/// remaining holes of at most max_hole_px pixels inpainted (Telea), then a median and a
/// bilateral filter on the valid pixels. Larger holes stay invalid.
struct DepthFilterOptions {
  int64_t closing_kernel = 5;  // px, odd
  int64_t max_hole_px = 400;   // larger invalid regions are not invented
  double inpaint_radius = 5;   // px
  int64_t median_kernel = 5;   // 3 or 5 (OpenCV's float median)
  int64_t bilateral_diameter = 5;
  double bilateral_sigma_m = 0.05;  // range sigma, metres
  double bilateral_sigma_px = 3;    // spatial sigma
};
cv::Mat clean_kinect_depth(const cv::Mat& metres, const DepthFilterOptions& options);

// ---- gaze ------------------------------------------------------------------------------

/// Whether a normalized point lies on the image ([0, 1] x [0, 1]; NaN is not).
inline bool inside_image(const Eigen::Vector2d& p) { return p.x() >= 0 && p.x() <= 1 && p.y() >= 0 && p.y() <= 1; }

/// A normalized point (x = (u + 0.5) / width, y likewise) of a pixel; valid when inside.
struct GazePoint {
  Eigen::Vector2d point{std::nan(""), std::nan("")};
  bool valid = false;
};
GazePoint normalized_gaze(const std::optional<Eigen::Vector2d>& pixel, int64_t width, int64_t height);

/// A gaze ray (direction in the OpenCV camera frame, from the camera centre, optional depth
/// in metres along it) -> its pinhole image point. Invalid: non-finite, zero or backward ray,
/// outside the image; the point is kept where it is finite.
GazePoint project_gaze_ray(const Eigen::Vector3d& direction, double depth_m, const PinholeIntrinsics& k);

}  // namespace egom2p::data
