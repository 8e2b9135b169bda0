#include "framework/util/geometry.h"

#include "framework/runtime/error.h"

#include <Eigen/SVD>

#include <cmath>

namespace egom2p::geometry {

Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& xyzw) {
  const double norm = xyzw.norm();
  EGOM2P_CHECK(std::isfinite(norm) && norm > 1e-12, DataError,
               "quaternion ({}, {}, {}, {}) is not a rotation (norm {})", xyzw[0], xyzw[1], xyzw[2], xyzw[3], norm);
  const Eigen::Quaterniond q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);  // Eigen takes w first
  return q.normalized().toRotationMatrix();
}

Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // q and -q are the same rotation: pick w >= 0
  return {q.x(), q.y(), q.z(), q.w()};
}

Vector6d rotation_to_6d(const Eigen::Matrix3d& r) {
  Vector6d six;
  six << r(0, 0), r(1, 0), r(2, 0), r(0, 1), r(1, 1), r(2, 1);
  return six;
}

Eigen::Matrix3d rotation_from_6d(const Vector6d& six) {
  const Eigen::Vector3d a1 = six.head<3>(), a2 = six.tail<3>();
  EGOM2P_CHECK(a1.norm() > 1e-12, DataError, "6D rotation has a zero first column");
  const Eigen::Vector3d b1 = a1.normalized();
  const Eigen::Vector3d c2 = a2 - b1.dot(a2) * b1;
  EGOM2P_CHECK(c2.norm() > 1e-12, DataError, "6D rotation has parallel columns");
  const Eigen::Vector3d b2 = c2.normalized();
  Eigen::Matrix3d r;
  r.col(0) = b1;
  r.col(1) = b2;
  r.col(2) = b1.cross(b2);
  return r;
}

Eigen::Matrix3d opencv_from_axes(const std::string& axes) {
  EGOM2P_CHECK(axes.size() == 3, DataError, "camera axes '{}': expected three letters from R L U D F B (OpenCV is RDF)",
               axes);
  // Each letter's direction in OpenCV's frame (x right, y down, z forward).
  auto direction = [&](char c) -> Eigen::Vector3d {
    switch (c) {
      case 'R':
        return {1, 0, 0};
      case 'L':
        return {-1, 0, 0};
      case 'D':
        return {0, 1, 0};
      case 'U':
        return {0, -1, 0};
      case 'F':
        return {0, 0, 1};
      case 'B':
        return {0, 0, -1};
    }
    throw DataError(fmt::format("camera axes '{}': '{}' is not one of R L U D F B", axes, c));
  };
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) m.col(i) = direction(axes[i]);
  EGOM2P_CHECK(std::abs(std::abs(m.determinant()) - 1) < 1e-9, DataError, "camera axes '{}' name the same axis twice",
               axes);
  return m;
}

Eigen::Matrix4d invert_rigid(const Eigen::Matrix4d& t) {
  Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d rt = t.topLeftCorner<3, 3>().transpose();
  inv.topLeftCorner<3, 3>() = rt;
  inv.topRightCorner<3, 1>() = -rt * t.topRightCorner<3, 1>();
  return inv;
}

Eigen::Matrix4d to_opencv_world_from_cam(const Eigen::Matrix4d& pose, const PoseConvention& c) {
  EGOM2P_CHECK(pose.allFinite(), DataError, "pose has a non-finite entry");
  Eigen::Matrix4d world_from_src = c.world_from_cam ? pose : invert_rigid(pose);
  // world' = W world; cam_src = M^-1 cam_cv, so R' = W R M^-1 and t' = W t (scaled).
  const Eigen::Matrix3d cv_from_src = opencv_from_axes(c.camera_axes);
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = c.world_change * world_from_src.topLeftCorner<3, 3>() * cv_from_src.transpose();
  out.topRightCorner<3, 1>() = c.metres_per_unit * (c.world_change * world_from_src.topRightCorner<3, 1>());
  const Eigen::Matrix3d r = out.topLeftCorner<3, 3>();
  EGOM2P_CHECK((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0, DataError,
               "pose conversion (camera axes {}) does not give a rotation: the world change and "
               "the camera axes differ in handedness",
               c.camera_axes);
  return out;
}

std::vector<Eigen::Matrix4d> relative_to_first(const std::vector<Eigen::Matrix4d>& poses) {
  std::vector<Eigen::Matrix4d> out;
  if (poses.empty()) return out;
  const Eigen::Matrix4d first_inv = invert_rigid(poses.front());
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back(first_inv * p);
  out.front() = Eigen::Matrix4d::Identity();  // exact, not 1e-17 noise
  return out;
}

Sim3 umeyama_alignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale) {
  EGOM2P_CHECK(src.cols() == dst.cols(), DataError, "alignment: {} source vs {} target points", src.cols(), dst.cols());
  EGOM2P_CHECK(src.cols() >= 3, DataError, "alignment needs >= 3 points, got {}", src.cols());
  const double n = static_cast<double>(src.cols());
  const Eigen::Vector3d mu_x = src.rowwise().mean(), mu_y = dst.rowwise().mean();
  const Eigen::Matrix3Xd x = src.colwise() - mu_x, y = dst.colwise() - mu_y;
  const double sigma_x2 = x.colwise().squaredNorm().sum() / n;
  EGOM2P_CHECK(sigma_x2 > 1e-18, DataError, "alignment: the source points are all the same");
  const Eigen::Matrix3d sigma = y * x.transpose() / n;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  Sim3 out;
  out.rotation = svd.matrixU() * s * svd.matrixV().transpose();
  out.scale = with_scale ? (svd.singularValues().asDiagonal() * s).trace() / sigma_x2 : 1.0;
  out.translation = mu_y - out.scale * out.rotation * mu_x;
  return out;
}

Vector9d pose_to_9d(const Eigen::Matrix4d& pose) {
  Vector9d nine;
  nine.head<6>() = rotation_to_6d(pose.topLeftCorner<3, 3>());
  nine.tail<3>() = pose.topRightCorner<3, 1>();
  return nine;
}

Eigen::Matrix4d pose_from_9d(const Vector9d& nine) {
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() = rotation_from_6d(nine.head<6>());
  pose.topRightCorner<3, 1>() = nine.tail<3>();
  return pose;
}

}  // namespace egom2p::geometry
