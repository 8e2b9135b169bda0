#include "data/fisheye_camera.h"

#include <Eigen/Dense>

#include <cmath>

namespace egom2p::data {

Eigen::Vector2d FisheyeRadTanThinPrism::distort(const Eigen::Vector2d& ab) const {
  const double f = p_[0], cx = p_[1], cy = p_[2];
  const double r = ab.norm();
  Eigen::Vector2d uv = ab;
  if (r > 1e-12) {
    const double theta = std::atan(r);
    const double t2 = theta * theta;
    double poly = 1, power = 1;
    for (int i = 0; i < 6; ++i) {
      power *= t2;
      poly += p_[3 + i] * power;
    }
    uv = (theta * poly / r) * ab;
  }
  const Eigen::Vector2d tangential(p_[9], p_[10]);
  const double r2 = uv.squaredNorm();
  const double r4 = r2 * r2;
  Eigen::Vector2d out = uv + 2 * uv.dot(tangential) * uv + r2 * tangential;
  out.x() += p_[11] * r2 + p_[12] * r4;
  out.y() += p_[13] * r2 + p_[14] * r4;
  return {f * out.x() + cx, f * out.y() + cy};
}

std::optional<Eigen::Vector2d> FisheyeRadTanThinPrism::project(const Eigen::Vector3d& point) const {
  if (!point.allFinite() || point.z() <= 0) return std::nullopt;
  return distort(point.head<2>() / point.z());
}

std::optional<Eigen::Vector3d> FisheyeRadTanThinPrism::unproject(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return std::nullopt;
  // Start from the equidistant guess theta ~ radius / f, then Gauss-Newton with a numeric
  // Jacobian (the distortion is smooth; 2x2 per step).
  const Eigen::Vector2d d = (pixel - Eigen::Vector2d(p_[1], p_[2])) / p_[0];
  const double rd = d.norm();
  Eigen::Vector2d ab = rd > 1e-12 ? Eigen::Vector2d(std::tan(std::min(rd, 1.5)) / rd * d) : d;
  for (int iter = 0; iter < 50; ++iter) {
    const Eigen::Vector2d residual = distort(ab) - pixel;
    if (residual.norm() < 1e-9) return Eigen::Vector3d(ab.x(), ab.y(), 1).normalized();
    Eigen::Matrix2d jacobian;
    const double h = 1e-7 * std::max(1.0, ab.norm());
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d step = ab;
      step[k] += h;
      jacobian.col(k) = (distort(step) - distort(ab)) / h;
    }
    if (std::abs(jacobian.determinant()) < 1e-12) return std::nullopt;
    ab -= jacobian.inverse() * residual;
    if (!ab.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace egom2p::data
