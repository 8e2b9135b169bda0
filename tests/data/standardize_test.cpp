#include "data/standardize.h"
#include "data/fisheye_camera.h"
#include "framework/runtime/error.h"
#include "framework/util/geometry.h"
#include "tests/test_support.h"

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

using namespace egom2p;
using namespace egom2p::data;
using Catch::Matchers::Contains;

namespace {
Eigen::Matrix4d pose_at(double t) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.topRightCorner<3, 1>() = Eigen::Vector3d(t, 0.5 * t, -2 * t);
  return p;
}
}  // namespace

TEST_CASE("clip times follow design.md §4.1", "[unit][standardize]") {
  const auto t = clip_times(10, 60, 30);
  CHECK(t.size() == 60);
  CHECK(t[0] == 10);
  CHECK(t[59] == Approx(10 + 59 / 30.0));
  CHECK_THROWS_WITH(check_increasing({0, 0.1, 0.1}, "x.csv"), Contains("x.csv") && Contains("sample 2"));
}

TEST_CASE("poses resample by timestamps: slerp + lerp, holes and ends are errors", "[unit][standardize]") {
  PoseStream s;
  for (int i = 0; i <= 100; ++i) {  // 100 Hz, uniform motion: interpolation is exact
    s.t.push_back(i * 0.01);
    s.world_from_cam.push_back(pose_at(i * 0.01));
  }
  const auto out = resample_poses(s, clip_times(0.0, 30, 30), 0.05, "traj");
  for (size_t k = 0; k < out.size(); ++k) CHECK((out[k] - pose_at(k / 30.0)).norm() < 1e-9);
  CHECK_THROWS_WITH(resample_poses(s, {1.5}, 0.05, "traj"), Contains("traj") && Contains("t = 1.5000"));
  s.t.erase(s.t.begin() + 40, s.t.begin() + 60);
  s.world_from_cam.erase(s.world_from_cam.begin() + 40, s.world_from_cam.begin() + 60);
  CHECK_THROWS_WITH(resample_poses(s, {0.45}, 0.05, "traj"), Contains("gap of 0.210 s"));
}

TEST_CASE("gaze resamples linearly, gaps and invalid samples stay marked", "[unit][standardize]") {
  PointStream g;
  for (int i = 0; i < 11; ++i) {  // 10 Hz
    g.t.push_back(i * 0.1);
    g.point.push_back({0.1 + 0.05 * i, 0.5});
    g.valid.push_back(i != 5);
  }
  const PointStream out = resample_points(g, {0.0, 0.05, 0.45, 0.5, 0.7, 1.2}, 0.15);
  CHECK(out.valid[0]);
  CHECK(out.point[1].x() == Approx(0.125));
  CHECK(out.valid[1]);
  CHECK_FALSE(out.valid[2]);  // next to the invalid sample 5
  CHECK_FALSE(out.valid[3]);  // on it
  CHECK(out.valid[4]);
  CHECK_FALSE(out.valid[5]);  // after the end
}

TEST_CASE("resize + centre crop updates intrinsics and normalized points consistently", "[unit][standardize]") {
  const CropResize c = CropResize::plan(640, 480, 64, 64);
  const PinholeIntrinsics k{525, 525, 319.5, 239.5, 640, 480};
  const PinholeIntrinsics k2 = c.apply(k);
  CHECK(k2.width == 64);
  CHECK(k2.cx == Approx(31.5).margin(0.51));  // the centre, up to the integer crop (85 - 64 = 21 px)
  CHECK(k2.fx == Approx(525 * 64 / 480.0).epsilon(0.01));
  // A 3D point projects to the same place before and after (through both paths).
  const Eigen::Vector3d p(0.1, -0.05, 1.0);
  const Eigen::Vector2d px(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
  const Eigen::Vector2d norm((px.x() + 0.5) / 640, (px.y() + 0.5) / 480);
  const Eigen::Vector2d px2(k2.fx * p.x() / p.z() + k2.cx, k2.fy * p.y() / p.z() + k2.cy);
  const Eigen::Vector2d n2 = c.apply_normalized(norm);
  CHECK((n2.x() * 64 - 0.5) == Approx(px2.x()).margin(1e-9));
  CHECK((n2.y() * 64 - 0.5) == Approx(px2.y()).margin(1e-9));
  // Pixels: a bright dot at a known spot lands where the intrinsics say.
  cv::Mat img = cv::Mat::zeros(480, 640, CV_8UC3);
  cv::circle(img, {static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y()))}, 8, {255, 255, 255},
             -1);
  const cv::Mat small = c.apply(img, false);
  CHECK(small.size() == cv::Size(64, 64));
  cv::Point peak;
  cv::Mat gray;
  cv::cvtColor(small, gray, cv::COLOR_RGB2GRAY);
  cv::GaussianBlur(gray, gray, {3, 3}, 0);
  cv::minMaxLoc(gray, nullptr, nullptr, nullptr, &peak);
  CHECK(std::abs(peak.x - px2.x()) <= 1.0);
  CHECK(std::abs(peak.y - px2.y()) <= 1.0);
}

TEST_CASE("depth: stored units -> metres -> inverse depth with an invalid mask", "[unit][standardize]") {
  cv::Mat stored = (cv::Mat_<uint16_t>(1, 4) << 0, 5000, 10000, 65535);
  const cv::Mat m = depth_to_metres(stored, 5000, "d.png");
  CHECK(m.at<float>(0, 1) == Approx(1.0));
  const cv::Mat inv = inverse_depth(m, 0.1, 10);
  CHECK(inv.at<float>(0, 0) == 0);  // hole
  CHECK(inv.at<float>(0, 2) == Approx(0.5));
  CHECK(inv.at<float>(0, 3) == 0);  // 13.1 m: beyond max
  CHECK_THROWS_WITH(depth_to_metres(cv::Mat::zeros(2, 2, CV_8U), 1000, "d8.png"),
                    Contains("d8.png") && Contains("16-bit") && Contains("8-bit"));
}

TEST_CASE("Kinect cleaning fills small holes of real depth, keeps large ones, denoises",
          "[unit][standardize][realdata]") {
  const std::string path = test::realdata("rgbd/open3d_single_pairs/TUM_depth.png");
  if (path.empty()) return;
  const cv::Mat stored = cv::imread(path, cv::IMREAD_UNCHANGED);
  REQUIRE(stored.type() == CV_16UC1);
  const cv::Mat metres = depth_to_metres(stored, 5000, path);
  // Punch small holes into valid surface and one big hole.
  cv::Mat damaged = metres.clone();
  std::mt19937 rng(5);
  std::vector<cv::Point> small_holes;
  while (small_holes.size() < 40) {
    const cv::Point p(100 + rng() % 440, 100 + rng() % 280);
    if (metres.at<float>(p) <= 0 || metres.at<float>(p) > 3) continue;
    cv::circle(damaged, p, 2, 0, -1);
    small_holes.push_back(p);
  }
  cv::rectangle(damaged, {300, 200}, {380, 280}, 0, -1);  // 81 x 81: larger than max_hole_px
  const int invalid_before = cv::countNonZero(damaged <= 0);
  const cv::Mat clean = clean_kinect_depth(damaged, DepthFilterOptions{});
  const int invalid_after = cv::countNonZero(clean <= 0);
  CHECK(invalid_after < invalid_before);
  int filled = 0;
  double error = 0;
  for (const cv::Point& p : small_holes)
    if (clean.at<float>(p) > 0) {
      ++filled;
      error += std::abs(clean.at<float>(p) - metres.at<float>(p));
    }
  CHECK(filled >= 38);
  CHECK(error / filled < 0.05);           // within 5 cm of the true surface
  CHECK(clean.at<float>(240, 340) == 0);  // the big hole is not invented
  // Denoising changes valid pixels only slightly.
  cv::Mat both = (metres > 0) & (clean > 0);
  cv::Mat diff;
  cv::absdiff(metres, clean, diff);
  CHECK(cv::mean(diff, both)[0] < 0.02);
}

TEST_CASE("Kinect cleaning: inpaint_radius, bilateral_diameter and bilateral_sigma_px take effect",
          "[unit][standardize]") {
  // A tilted plane, 1 to 2 m, with 1 cm noise.
  cv::Mat metres(48, 64, CV_32FC1);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 0.01f);
  for (int y = 0; y < metres.rows; ++y)
    for (int x = 0; x < metres.cols; ++x) metres.at<float>(y, x) = 1.0f + x / 64.0f + noise(rng);
  DepthFilterOptions o;
  // Without holes the cleaning is OpenCV's median, then its bilateral filter with these settings.
  cv::Mat median;
  cv::medianBlur(metres, median, static_cast<int>(o.median_kernel));
  for (int diameter : {3, 9})
    for (double sigma_px : {0.5, 4.0}) {
      o.bilateral_diameter = diameter;
      o.bilateral_sigma_px = sigma_px;
      cv::Mat expected;
      cv::bilateralFilter(median, expected, diameter, o.bilateral_sigma_m, sigma_px);
      CHECK(cv::norm(clean_kinect_depth(metres, o), expected, cv::NORM_INF) == 0);
    }
  // A wider spatial sigma smooths more: the residual against the plane shrinks.
  o.bilateral_diameter = 9;
  o.bilateral_sigma_m = 1.0;  // the range kernel lets all of the noise through
  const auto residual = [&](double sigma_px) {
    o.bilateral_sigma_px = sigma_px;
    const cv::Mat clean = clean_kinect_depth(metres, o);
    double sum = 0;
    for (int y = 8; y < 40; ++y)
      for (int x = 8; x < 56; ++x) sum += std::abs(clean.at<float>(y, x) - (1.0f + x / 64.0f));
    return sum / (32 * 48);
  };
  const double narrow = residual(0.3), wide = residual(4.0);
  INFO("mean residual: sigma_px 0.3 " << narrow << ", 4.0 " << wide);
  CHECK(wide < 0.8 * narrow);
  // The inpainting radius decides which neighbours fill a hole (after a closing too small to).
  cv::Mat holed = metres.clone();
  cv::rectangle(holed, {20, 16}, {29, 25}, 0, -1);  // 10 x 10
  o.closing_kernel = 1;
  o.bilateral_diameter = 1;
  o.inpaint_radius = 1;
  const cv::Mat near = clean_kinect_depth(holed, o);
  o.inpaint_radius = 12;
  const cv::Mat far = clean_kinect_depth(holed, o);
  const cv::Rect hole(20, 16, 10, 10);
  CHECK(cv::countNonZero(near(hole) > 0) == 100);  // filled: below max_hole_px
  CHECK(cv::norm(near(hole), far(hole), cv::NORM_INF) > 1e-4);
}

TEST_CASE("gaze rays reproject to 2D points, NaN, backward and outside are marked", "[unit][standardize]") {
  const PinholeIntrinsics k{100, 100, 63.5, 47.5, 128, 96};
  // A ray through pixel (90, 20).
  const Eigen::Vector3d ray((90 - 63.5) / 100, (20 - 47.5) / 100, 1);
  const GazePoint g = project_gaze_ray(ray * 3.0, 2.0, k);
  CHECK(g.valid);
  CHECK(g.point.x() == Approx(90.5 / 128));
  CHECK(g.point.y() == Approx(20.5 / 96));
  CHECK_FALSE(project_gaze_ray({0, 0, -1}, 1, k).valid);
  CHECK_FALSE(project_gaze_ray({std::nan(""), 0, 1}, 1, k).valid);
  const GazePoint out = project_gaze_ray({1, 0, 1}, 1, k);  // 45 degrees right: off the image
  CHECK_FALSE(out.valid);
  CHECK(out.point.x() > 1);  // kept, marked
}

TEST_CASE("FisheyeRadTanThinPrism: projection against its inverse, real Aria RGB parameters", "[unit][standardize]") {
  // camera-rgb of realdata's factory calibration (Aria Gen1).
  const FisheyeRadTanThinPrism cam({1221.882015735315, 1462.729668220901, 1465.929424505965, 0.4060356696288849,
                                    -0.489948419647729, 0.1745652818132035, 1.132983686620576, -1.701635218233742,
                                    0.6511555293441647, 0.0006211469747214578, 1.932200015697112e-05,
                                    -1.485525650871087e-05, 0.0002601225712292815, -0.0006582109778598294,
                                    3.761395141407565e-05});
  CHECK((*cam.project({0, 0, 1}) - Eigen::Vector2d(1462.729668220901, 1465.929424505965)).norm() < 1e-9);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0, 1.0), phi(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const double th = angle(rng), ph = phi(rng);  // within ~57 degrees of the axis
    const Eigen::Vector3d ray(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    const auto px = cam.project(ray * 2.5);
    REQUIRE(px);
    const auto back = cam.unproject(*px);
    REQUIRE(back);
    CHECK((*back - ray).norm() < 1e-7);
  }
  CHECK_FALSE(cam.project({0, 0, -1}));
  // Without distortion the model is equidistant: r = f theta.
  std::array<double, 15> p{};
  p[0] = 500, p[1] = 320, p[2] = 240;
  const FisheyeRadTanThinPrism ideal(p);
  const auto px = ideal.project({std::tan(0.3), 0, 1});
  CHECK(px->x() == Approx(320 + 500 * 0.3));
}
