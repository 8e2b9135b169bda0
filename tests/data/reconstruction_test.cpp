#include "data/reconstruction.h"
#include "data/report_plots.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>

using namespace egom2p;

namespace {

// A static tilted wall n.X = d seen by a pinhole camera at `pose` (camera-to-world): the exact
// depth of every pixel centre, as a renderer of a synthetic clip would produce it.
cv::Mat wall_depth(const PinholeIntrinsics& k, const Eigen::Matrix4d& pose, const Eigen::Vector3d& n, double d) {
  cv::Mat depth(static_cast<int>(k.height), static_cast<int>(k.width), CV_32FC1);
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d o = pose.topRightCorner<3, 1>();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray = r * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      depth.at<float>(v, u) = static_cast<float>((d - n.dot(o)) / n.dot(ray));  // z of the hit in the camera
    }
  return depth;
}

Eigen::Matrix4d pose_of(double yaw_deg, const Eigen::Vector3d& t) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.topRightCorner<3, 1>() = t;
  return p;
}

}  // namespace

TEST_CASE("reconstruction: frames of a static surface coincide in the world", "[unit][reconstruct]") {
  const PinholeIntrinsics k{50, 50, 31.5, 31.5, 64, 64};
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const double d = 4.0;
  const Eigen::Matrix4d pi = Eigen::Matrix4d::Identity(), pj = pose_of(6.0, {0.25, -0.1, 0.3});
  const auto a = data::backproject(wall_depth(k, pi, n, d), cv::Mat(), k, pi);
  const auto b = data::backproject(wall_depth(k, pj, n, d), cv::Mat(), k, pj);
  REQUIRE(a.size() == 64 * 64);
  REQUIRE(b.size() == 64 * 64);
  // Every point of both frames lies on the wall.
  for (const auto* cloud : {&a, &b})
    for (const auto& p : *cloud) REQUIRE(std::abs(n.dot(Eigen::Vector3d(p.x, p.y, p.z)) - d) < 1e-4);
  // A point of frame i and the point frame j sees at (the nearest pixel to) its projection are
  // the same surface point, to within the pixel's footprint on the wall (~z / f).
  auto worst_mismatch = [&](const std::vector<data::ColouredPoint>& cloud_j, const Eigen::Matrix4d& pose_j) {
    double worst = 0;
    const Eigen::Matrix4d cam_from_world = pose_j.inverse();
    for (const auto& p : a) {
      const Eigen::Vector4d c = cam_from_world * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      const long u = std::lround(k.fx * c.x() / c.z() + k.cx), v = std::lround(k.fy * c.y() / c.z() + k.cy);
      if (u < 0 || v < 0 || u >= 64 || v >= 64) continue;
      const auto& q = cloud_j[static_cast<size_t>(v * 64 + u)];
      worst = std::max(worst, (Eigen::Vector3d(p.x, p.y, p.z) - Eigen::Vector3d(q.x, q.y, q.z)).norm());
    }
    return worst;
  };
  const double footprint = 4.5 / 50.0;  // metres per pixel at the far side of the wall
  CHECK(worst_mismatch(b, pj) < 0.75 * footprint);
  // Placing frame j with the wrong pose (the rotation left out) breaks the agreement.
  const Eigen::Matrix4d wrong = pose_of(0.0, {0.25, -0.1, 0.3});
  const auto b_wrong = data::backproject(wall_depth(k, pj, n, d), cv::Mat(), k, wrong);
  CHECK(worst_mismatch(b_wrong, pj) > 2 * footprint);
}

TEST_CASE("reconstruction: stride, colours, invalid depth, and the PLY file", "[unit][reconstruct]") {
  test::TempDir dir;
  const PinholeIntrinsics k{10, 10, 1.5, 1.5, 4, 4};
  cv::Mat depth(4, 4, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(0, 0) = 0;  // no point where depth is missing
  cv::Mat rgb(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  const auto all = data::backproject(depth, rgb, k, Eigen::Matrix4d::Identity());
  CHECK(all.size() == 15);
  CHECK((all[0].r == 10 && all[0].g == 20 && all[0].b == 30));
  CHECK(all[0].x == Approx((1 - 1.5) / 10 * 2));  // pixel (1, 0)
  CHECK(all[0].z == Approx(2));
  CHECK(data::backproject(depth, cv::Mat(), k, Eigen::Matrix4d::Identity(), 2).size() == 3);  // (0,0) is invalid
  // Half the resolution: the intrinsics scale with it.
  cv::Mat small(2, 2, CV_32FC1, cv::Scalar(1.0f));
  const auto s = data::backproject(small, cv::Mat(), k, Eigen::Matrix4d::Identity());
  CHECK(s[0].x == Approx((0 - ((1.5 + 0.5) * 0.5 - 0.5)) / 5.0));
  const std::string ply = (dir.path() / "cloud.ply").string();
  data::write_ply(ply, all);
  const std::string bytes = test::read_text(ply);
  const std::string header_end = "end_header\n";
  REQUIRE(bytes.find(header_end) != std::string::npos);
  CHECK(bytes.find("element vertex 15\n") != std::string::npos);
  CHECK(bytes.size() == bytes.find(header_end) + header_end.size() + 15 * 15);
}

TEST_CASE("reconstruction: read_ply gives back what write_ply wrote and names a bad file", "[unit][reconstruct]") {
  test::TempDir dir;
  const std::vector<data::ColouredPoint> points{{1.5f, -2.f, 3.25f, 10, 20, 30}, {0.f, 0.f, 1.f, 255, 0, 7}};
  data::write_ply((dir / "a.ply").string(), points);
  const auto back = data::read_ply((dir / "a.ply").string());
  REQUIRE(back.size() == 2);
  CHECK(back[0].x == 1.5f);
  CHECK(back[0].z == 3.25f);
  CHECK(back[1].r == 255);
  CHECK(back[1].b == 7);
  auto error_of = [](const std::string& path) {
    try {
      data::read_ply(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  test::write_text(dir / "ascii.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  CHECK_THAT(error_of((dir / "ascii.ply").string()), Catch::Contains("ascii.ply: not a binary PLY"));
  const std::string whole = test::read_text(dir / "a.ply");
  test::write_text(dir / "short.ply", whole.substr(0, whole.size() - 4));
  CHECK_THAT(error_of((dir / "short.ply").string()), Catch::Contains("short.ply: ends before its 2 vertices"));
  CHECK_THAT(error_of((dir / "none.ply").string()), Catch::Contains("none.ply: cannot open"));
}

TEST_CASE("report plots: a chart of its series, a named error without points", "[unit][reconstruct]") {
  data::PlotOptions o;
  o.title = "losses";
  const cv::Mat img = data::line_plot({{"a", {0, 1, 2}, {3, 2, 1}, data::plot_colour(0)}}, o);
  CHECK(img.cols == o.width);
  CHECK(img.rows == o.height);
  CHECK(cv::countNonZero(img.reshape(1) != 255) > 100);  // axes, labels and the line are drawn
  try {
    data::line_plot({{"a", {0, 1}, {NAN, NAN}, data::plot_colour(0)}}, o);
    FAIL("no error for a plot without finite points");
  } catch (const DataError& e) {
    CHECK_THAT(e.what(), Catch::Contains("plot 'losses': no finite points"));
  }
  // A non-finite point is a gap, not a line from its neighbours across it (invalid gaze samples).
  auto coloured = [&](double middle) {
    const cv::Scalar c = data::plot_colour(1);
    const cv::Mat img = data::line_plot({{"a", {0, 1, 2, 3, 4}, {0, 0, middle, 1, 1}, c}}, o);
    cv::Mat hit;
    cv::inRange(img, c, c, hit);
    return cv::countNonZero(hit);
  };
  CHECK(coloured(NAN) < coloured(0.5) - 20);
}
