#include "data/standardize.h"

#include "framework/runtime/error.h"

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include <algorithm>
#include <cmath>

namespace egom2p::data {
namespace {
constexpr double kTimeEps = 1e-6;  // seconds: targets this close to a span end are inside it

// Index i with t[i] <= x < t[i + 1] (clamped to [0, n - 2]).
size_t bracket(const std::vector<double>& t, double x) {
  auto it = std::upper_bound(t.begin(), t.end(), x);
  size_t i = it == t.begin() ? 0 : static_cast<size_t>(it - t.begin()) - 1;
  return std::min(i, t.size() >= 2 ? t.size() - 2 : 0);
}
}  // namespace

void check_increasing(const std::vector<double>& t, const std::string& what, bool allow_repeats) {
  for (size_t i = 0; i < t.size(); ++i) {
    EGOM2P_CHECK(std::isfinite(t[i]), DataError, "{}: timestamp {} is not finite", what, i);
    const bool in_order = i == 0 || t[i] > t[i - 1] || (allow_repeats && t[i] == t[i - 1]);
    EGOM2P_CHECK(in_order, DataError, "{}: timestamps {} at sample {} ({} after {})", what,
                 allow_repeats ? "decrease" : "not increasing", i, t[i], t[i - 1]);
  }
}

std::vector<Eigen::Matrix4d> resample_poses(const PoseStream& poses, const std::vector<double>& targets,
                                            double max_gap_s, const std::string& what) {
  const auto& t = poses.t;
  EGOM2P_CHECK(t.size() == poses.world_from_cam.size(), DataError, "{}: {} times for {} poses", what, t.size(),
               poses.world_from_cam.size());
  EGOM2P_CHECK(t.size() >= 2, DataError, "{}: a trajectory needs at least 2 poses, has {}", what, t.size());
  std::vector<Eigen::Matrix4d> out;
  out.reserve(targets.size());
  for (double x : targets) {
    EGOM2P_CHECK(x >= t.front() - kTimeEps && x <= t.back() + kTimeEps, DataError,
                 "{}: no pose at t = {:.4f} s (trajectory spans {:.4f} .. {:.4f} s)", what, x, t.front(), t.back());
    const size_t i = bracket(t, x);
    const double gap = t[i + 1] - t[i];
    EGOM2P_CHECK(gap <= max_gap_s + kTimeEps, DataError,
                 "{}: gap of {:.3f} s in the trajectory at t = {:.4f} s (at most {:.3f} s interpolated)", what, gap,
                 t[i], max_gap_s);
    const double a = std::clamp((x - t[i]) / gap, 0.0, 1.0);
    const Eigen::Matrix4d& p0 = poses.world_from_cam[i];
    const Eigen::Matrix4d& p1 = poses.world_from_cam[i + 1];
    const Eigen::Quaterniond q0(Eigen::Matrix3d(p0.topLeftCorner<3, 3>()));
    const Eigen::Quaterniond q1(Eigen::Matrix3d(p1.topLeftCorner<3, 3>()));
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
    p.topLeftCorner<3, 3>() = q0.slerp(a, q1).normalized().toRotationMatrix();
    p.topRightCorner<3, 1>() = (1 - a) * p0.topRightCorner<3, 1>() + a * p1.topRightCorner<3, 1>();
    out.push_back(p);
  }
  return out;
}

PointStream resample_points(const PointStream& gaze, const std::vector<double>& targets, double max_gap_s) {
  PointStream out;
  const Eigen::Vector2d nan(std::nan(""), std::nan(""));
  for (double x : targets) {
    out.t.push_back(x);
    const SamplePosition p = locate_sample(gaze.t, gaze.valid, x, max_gap_s);
    if (p.outside) {
      out.point.push_back(nan);
      out.valid.push_back(false);
    } else if (p.kind == SamplePosition::Kind::kBetween) {
      out.point.push_back((1 - p.a) * gaze.point[p.lo] + p.a * gaze.point[p.hi]);
      out.valid.push_back(true);
    } else {  // on a sample: taken as it is; neither: the nearest, invalid
      out.point.push_back(gaze.point[p.nearest]);
      out.valid.push_back(p.kind == SamplePosition::Kind::kOnSample && gaze.valid[p.nearest]);
    }
  }
  return out;
}

CropResize CropResize::plan(int64_t src_width, int64_t src_height, int64_t dst_width, int64_t dst_height) {
  EGOM2P_CHECK(src_width > 0 && src_height > 0 && dst_width > 0 && dst_height > 0, DataError,
               "cannot resize {}x{} to {}x{}", src_width, src_height, dst_width, dst_height);
  CropResize c;
  c.src_width = src_width;
  c.src_height = src_height;
  c.dst_width = dst_width;
  c.dst_height = dst_height;
  c.scale = std::max(static_cast<double>(dst_width) / src_width, static_cast<double>(dst_height) / src_height);
  const int64_t rw = std::max<int64_t>(dst_width, std::llround(src_width * c.scale));
  const int64_t rh = std::max<int64_t>(dst_height, std::llround(src_height * c.scale));
  c.crop_x = static_cast<double>((rw - dst_width) / 2);
  c.crop_y = static_cast<double>((rh - dst_height) / 2);
  return c;
}

namespace {
int64_t resized(int64_t src, double scale, int64_t dst) { return std::max<int64_t>(dst, std::llround(src * scale)); }
}  // namespace

int64_t CropResize::resized_width() const { return resized(src_width, scale, dst_width); }
int64_t CropResize::resized_height() const { return resized(src_height, scale, dst_height); }

cv::Mat CropResize::crop(const cv::Mat& image) const {
  EGOM2P_CHECK(image.cols == resized_width() && image.rows == resized_height(), DataError,
               "resized frame is {}x{}, expected {}x{}", image.cols, image.rows, resized_width(), resized_height());
  return image(cv::Rect(static_cast<int>(crop_x), static_cast<int>(crop_y), static_cast<int>(dst_width),
                        static_cast<int>(dst_height)))
      .clone();
}

cv::Mat CropResize::apply(const cv::Mat& image, bool nearest) const {
  EGOM2P_CHECK(image.cols == src_width && image.rows == src_height, DataError,
               "frame is {}x{}, the recording's frames are {}x{}", image.cols, image.rows, src_width, src_height);
  const int rw = static_cast<int>(resized(src_width, scale, dst_width));
  const int rh = static_cast<int>(resized(src_height, scale, dst_height));
  cv::Mat big;
  if (rw == image.cols && rh == image.rows) {
    big = image;
  } else {
    const int interpolation = nearest ? cv::INTER_NEAREST_EXACT : scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC;
    cv::resize(image, big, cv::Size(rw, rh), 0, 0, interpolation);
  }
  return big(cv::Rect(static_cast<int>(crop_x), static_cast<int>(crop_y), static_cast<int>(dst_width),
                      static_cast<int>(dst_height)))
      .clone();
}

PinholeIntrinsics CropResize::apply(const PinholeIntrinsics& k) const {
  const double sx = static_cast<double>(resized(src_width, scale, dst_width)) / src_width;
  const double sy = static_cast<double>(resized(src_height, scale, dst_height)) / src_height;
  return {k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5 - crop_x, (k.cy + 0.5) * sy - 0.5 - crop_y,
          dst_width, dst_height};
}

Eigen::Vector2d CropResize::apply_normalized(const Eigen::Vector2d& p) const {
  const double rw = static_cast<double>(resized(src_width, scale, dst_width));
  const double rh = static_cast<double>(resized(src_height, scale, dst_height));
  return {(p.x() * rw - crop_x) / dst_width, (p.y() * rh - crop_y) / dst_height};
}

cv::Mat depth_to_metres(const cv::Mat& stored, double depth_scale, const std::string& what) {
  EGOM2P_CHECK(stored.channels() == 1 && stored.depth() == CV_16U, DataError,
               "{}: depth must be a 16-bit single-channel image, got {}-bit with {} channel(s)", what,
               stored.depth() == CV_8U    ? 8
               : stored.depth() == CV_16U ? 16
                                          : 32,
               stored.channels());
  EGOM2P_CHECK(depth_scale > 0, DataError, "{}: depth_scale must be positive", what);
  cv::Mat metres;
  stored.convertTo(metres, CV_32F, 1.0 / depth_scale);
  return metres;
}

cv::Mat inverse_depth(const cv::Mat& metres, double min_m, double max_m) {
  EGOM2P_CHECK(metres.type() == CV_32FC1, DataError, "inverse_depth needs metres as CV_32FC1");
  cv::Mat inv(metres.size(), CV_32FC1);
  for (int r = 0; r < metres.rows; ++r) {
    const float* d = metres.ptr<float>(r);
    float* o = inv.ptr<float>(r);
    for (int c = 0; c < metres.cols; ++c)
      o[c] = std::isfinite(d[c]) && d[c] > min_m && d[c] <= max_m ? 1.0f / d[c] : 0.0f;
  }
  return inv;
}

cv::Mat clean_kinect_depth(const cv::Mat& metres, const DepthFilterOptions& o) {
  EGOM2P_CHECK(metres.type() == CV_32FC1, DataError, "clean_kinect_depth needs metres as CV_32FC1");
  EGOM2P_CHECK(o.median_kernel == 3 || o.median_kernel == 5, DataError,
               "depth median kernel must be 3 or 5 (OpenCV's float median), got {}", o.median_kernel);
  cv::Mat depth = metres.clone();
  cv::patchNaNs(depth, 0);
  cv::Mat holes = depth <= 0;
  if (static_cast<size_t>(cv::countNonZero(holes)) == depth.total()) return depth;  // nothing valid to fill from

  // 1. Closing: small gaps take the surrounding surface's depth.
  const int kc = static_cast<int>(o.closing_kernel | 1);
  cv::Mat closed;
  cv::morphologyEx(depth, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {kc, kc}));
  closed.copyTo(depth, holes);
  holes = depth <= 0;

  // 2. Inpainting of every remaining hole, so the filters below never see zeros; the large
  //    holes are reset to invalid at the end.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(holes, labels, stats, centroids, 8, CV_32S);
  cv::Mat large = cv::Mat::zeros(depth.size(), CV_8U);
  for (int label = 1; label < n; ++label)
    if (stats.at<int>(label, cv::CC_STAT_AREA) > o.max_hole_px) large.setTo(255, labels == label);
  cv::Mat filled = depth;
  if (n > 1) cv::inpaint(depth, holes, filled, o.inpaint_radius, cv::INPAINT_TELEA);

  // 3. Denoising.
  cv::Mat median, smooth;
  cv::medianBlur(filled, median, static_cast<int>(o.median_kernel));
  cv::bilateralFilter(median, smooth, static_cast<int>(o.bilateral_diameter), o.bilateral_sigma_m,
                      o.bilateral_sigma_px);
  smooth.setTo(0, large);
  return smooth;
}

GazePoint normalized_gaze(const std::optional<Eigen::Vector2d>& pixel, int64_t width, int64_t height) {
  GazePoint g;
  if (!pixel || !pixel->allFinite()) return g;
  g.point = {(pixel->x() + 0.5) / width, (pixel->y() + 0.5) / height};
  g.valid = inside_image(g.point);
  return g;
}

GazePoint project_gaze_ray(const Eigen::Vector3d& direction, double depth_m, const PinholeIntrinsics& k) {
  if (!direction.allFinite() || direction.norm() < 1e-12) return {};
  Eigen::Vector3d point = direction.normalized();
  if (std::isfinite(depth_m) && depth_m > 0) point *= depth_m;
  if (point.z() <= 0) return {};
  const Eigen::Vector2d pixel(k.fx * point.x() / point.z() + k.cx, k.fy * point.y() / point.z() + k.cy);
  return normalized_gaze(pixel, k.width, k.height);
}

}  // namespace egom2p::data
