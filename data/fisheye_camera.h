#pragma once
// Project Aria's FisheyeRadTanThinPrism ("Fisheye624") camera model, as documented by
// projectaria_tools: 15 parameters [f, cx, cy, k0..k5, p0, p1, s0..s3]. For a point (x, y, z)
// in the camera frame: a = x/z, b = y/z, r = |(a, b)|, theta = atan(r),
// theta_d = theta (1 + k0 theta^2 + ... + k5 theta^12), uv = theta_d / r (a, b);
// tangential: uv += 2 (uv . p) uv + |uv|^2 p; thin prism: u += s0 |uv|^2 + s1 |uv|^4,
// v += s2 |uv|^2 + s3 |uv|^4 (|uv| before the tangential term); pixel = f uv + (cx, cy).

#include <Eigen/Core>

#include <array>
#include <optional>

namespace egom2p::data {

class FisheyeRadTanThinPrism {
 public:
  static constexpr int kNumParams = 15;
  explicit FisheyeRadTanThinPrism(const std::array<double, kNumParams>& params) : p_(params) {}

  /// Pixel of a camera-frame point; nullopt behind the camera (z <= 0) or not finite.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point) const;
  /// Unit ray (z > 0) of a pixel, by Gauss-Newton on the projection; nullopt when it does not
  /// converge (outside the model's valid field of view).
  std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& pixel) const;

  const std::array<double, kNumParams>& params() const { return p_; }

 private:
  Eigen::Vector2d distort(const Eigen::Vector2d& ab) const;  // normalized (a, b) -> pixel
  std::array<double, kNumParams> p_;
};

}  // namespace egom2p::data
