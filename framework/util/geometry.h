#pragma once
// Rotations and poses (design.md §4.2, 11; Eigen): quaternion <-> matrix <-> 6D, camera axis
// conventions, relative-to-first trajectories and Umeyama Sim(3)/SE(3) alignment.
// Poses are named as in COLMAP: world_from_cam maps a point in the camera frame to the world.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace egom2p::geometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Hamilton unit quaternion (x, y, z, w) -> rotation matrix; the input is normalized
/// (DataError when its norm is ~0 or not finite).
Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& xyzw);
/// Rotation matrix -> Hamilton quaternion (x, y, z, w) with w >= 0.
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& rotation);

/// The 6D rotation representation: first two columns, [r00, r10, r20, r01, r11, r21]
/// (the order of the camera tokenizer's input, design.md §4.1).
Vector6d rotation_to_6d(const Eigen::Matrix3d& rotation);
/// Gram-Schmidt back to a rotation: b1 = n(a1), b2 = n(a2 - (b1.a2) b1), b3 = b1 x b2.
Eigen::Matrix3d rotation_from_6d(const Vector6d& six);

using Vector9d = Eigen::Matrix<double, 9, 1>;
/// The camera tokenizer's pose vector (design.md §4.1): [r00, r10, r20, r01, r11, r21, tx, ty, tz].
Vector9d pose_to_9d(const Eigen::Matrix4d& pose);
/// Back to a rigid 4x4 pose, the rotation through rotation_from_6d (Gram-Schmidt).
Eigen::Matrix4d pose_from_9d(const Vector9d& nine);

/// Camera axes as three letters, the directions of +x, +y, +z: R/L (right/left), U/D (up/down),
/// F/B (forward/back). "RDF" = OpenCV, "RUB" = OpenGL / ARKit, "FLU" = ROS body, "RUF" = Unity.
/// Returns M with point_in_opencv = M * point_in_those_axes (det -1 for left-handed axes).
Eigen::Matrix3d opencv_from_axes(const std::string& axes);

/// How a source states its poses.
struct PoseConvention {
  std::string camera_axes = "RDF";                             // axes of the camera frame (see opencv_from_axes)
  bool world_from_cam = true;                                  // false: the source stores cam_from_world
  Eigen::Matrix3d world_change = Eigen::Matrix3d::Identity();  // target world <- source world
  double metres_per_unit = 1.0;                                // translation unit (0.001 for millimetres)
};

/// A source pose (4x4) -> world_from_cam with OpenCV camera axes, in metres. DataError when the
/// result is not a rotation (e.g. a left-handed camera frame with a right-handed world).
Eigen::Matrix4d to_opencv_world_from_cam(const Eigen::Matrix4d& pose, const PoseConvention& c);

/// Inverse of a rigid 4x4 transform.
Eigen::Matrix4d invert_rigid(const Eigen::Matrix4d& transform);

/// world_from_cam relative to the first pose: rel_i = inv(P_0) * P_i (row 0 = identity).
std::vector<Eigen::Matrix4d> relative_to_first(const std::vector<Eigen::Matrix4d>& world_from_cam);

/// dst ~ scale * rotation * src + translation.
struct Sim3 {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * rotation * p + translation; }
};

/// Umeyama (1991) least-squares alignment of src (3 x n) onto dst (3 x n), as evo computes it:
/// Sigma = (1/n) sum (y - mu_y)(x - mu_x)^T = U D V^T, S = diag(1, 1, -1) if det U det V < 0,
/// R = U S V^T, c = tr(D S) / sigma_x^2 (1 when !with_scale), t = mu_y - c R mu_x.
/// DataError for fewer than 3 points or degenerate (collinear-to-a-point) src.
Sim3 umeyama_alignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale);

}  // namespace egom2p::geometry
