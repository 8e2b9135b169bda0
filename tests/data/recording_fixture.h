#pragma once
// A `generic` recording written by the tests: a video made with the project's writer whose
// frame i carries i in its red channel, an OpenGL-convention trajectory with known motion, and
// gaze rays through known pixels.

#include "data/video_io.h"
#include "tests/test_support.h"

#include <fmt/format.h>
#include <Eigen/Geometry>

#include <cmath>
#include <string>

namespace egom2p::test {

struct FixtureRecording {
  int width = 128, height = 96;
  double fps = 30;
  double seconds = 5;
  double fx = 100, cx = 63.5, cy = 47.5;
  bool with_video = true, with_trajectory = true, with_gaze = true, with_intrinsics = true;

  int frames() const { return static_cast<int>(std::lround(seconds * fps)); }
  // OpenGL (right-up-back) world_from_cam: walking along -z while turning about y.
  static Eigen::Matrix4d gl_pose(double t) {
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
    p.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.05 * std::sin(t), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    p.topRightCorner<3, 1>() = Eigen::Vector3d(0.2 * t, 1.6 + 0.02 * std::sin(3 * t), -0.8 * t);
    return p;
  }
  // The gaze target pixel at time t (moves across the image; leaves it at the end).
  Eigen::Vector2d gaze_pixel(double t) const { return {20 + 25 * t, 30 + 5 * t}; }

  void write(const std::filesystem::path& dir) const {
    std::filesystem::create_directories(dir);
    std::string yaml;
    if (with_intrinsics)
      yaml += fmt::format("intrinsics: {{fx: {}, fy: {}, cx: {}, cy: {}, width: {}, height: {}}}\n", fx, fx, cx, cy,
                          width, height);
    yaml += "trajectory: {camera_axes: RUB, direction: world_from_cam, units: m}\n";
    write_text(dir / "recording.yaml", yaml);
    if (with_video) {
      data::VideoEncodeOptions options;
      options.fps = fps;
      options.preset = "ultrafast";
      data::VideoWriter writer((dir / "video.mp4").string(), width, height, options);
      for (int i = 0; i < frames(); ++i) {
        cv::Mat m(height, width, CV_8UC3, cv::Scalar(40 + i % 200, 128, 90));
        writer.write(m);
      }
      writer.finish();
    }
    if (with_trajectory) {
      std::string csv = "t,tx,ty,tz,qx,qy,qz,qw\n";
      for (int i = 0; i < frames(); ++i) {
        const double t = i / fps;
        const Eigen::Matrix4d p = gl_pose(t);
        const Eigen::Quaterniond q(Eigen::Matrix3d(p.topLeftCorner<3, 3>()));
        csv += fmt::format("{},{},{},{},{},{},{},{}\n", t, p(0, 3), p(1, 3), p(2, 3), q.x(), q.y(), q.z(), q.w());
      }
      write_text(dir / "trajectory.csv", csv);
    }
    if (with_gaze) {
      std::string csv = "t,dx,dy,dz,depth\n";
      for (int i = 0; i < frames(); ++i) {
        const double t = i / fps;
        const Eigen::Vector2d px = gaze_pixel(t);
        const Eigen::Vector3d ray((px.x() - cx) / fx, (px.y() - cy) / fx, 1);
        csv += fmt::format("{},{},{},{},{}\n", t, ray.x(), ray.y(), ray.z(), 1.5);
      }
      write_text(dir / "gaze.csv", csv);
    }
  }
};

}  // namespace egom2p::test
