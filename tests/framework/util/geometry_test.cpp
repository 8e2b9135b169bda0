#include "framework/util/geometry.h"
#include "framework/runtime/error.h"

#include <catch2/catch.hpp>

#include <random>

using namespace egom2p;
using namespace egom2p::geometry;

namespace {

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return rotation_from_quaternion(Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)));
}

Eigen::Matrix4d pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.topLeftCorner<3, 3>() = r;
  p.topRightCorner<3, 1>() = t;
  return p;
}

bool is_rotation(const Eigen::Matrix3d& r) {
  return (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-9 && std::abs(r.determinant() - 1) < 1e-9;
}

}  // namespace

TEST_CASE("geometry: random rotations survive 6D and quaternion round trips", "[framework][geometry]") {
  std::mt19937_64 rng(42);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng);
    REQUIRE(is_rotation(r));
    CHECK((rotation_from_6d(rotation_to_6d(r)) - r).norm() < 1e-12);
    const Eigen::Vector4d q = quaternion_from_rotation(r);
    CHECK(q[3] >= 0);
    CHECK((rotation_from_quaternion(q) - r).norm() < 1e-12);
    CHECK((quaternion_from_rotation(rotation_from_quaternion(q)) - q).norm() < 1e-12);
  }
  // The 6D order is the tokenizer's: first column, then second.
  Eigen::Matrix3d r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // 90 degrees about z
  Vector6d expected;
  expected << 0, 1, 0, -1, 0, 0;
  CHECK(rotation_to_6d(r) == expected);
}

TEST_CASE("geometry: 6D Gram-Schmidt turns any two columns into a rotation", "[framework][geometry]") {
  Vector6d six;
  six << 2, 0, 0, 1, 3, 0;  // not orthonormal
  const Eigen::Matrix3d r = rotation_from_6d(six);
  CHECK(is_rotation(r));
  CHECK((r.col(0) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);
  CHECK((r.col(1) - Eigen::Vector3d(0, 1, 0)).norm() < 1e-12);
  six << 1, 0, 0, 2, 0, 0;
  CHECK_THROWS_AS(rotation_from_6d(six), DataError);
  CHECK_THROWS_AS(rotation_from_quaternion(Eigen::Vector4d::Zero()), DataError);
}

TEST_CASE("geometry: camera axis conventions", "[framework][geometry]") {
  CHECK(opencv_from_axes("RDF") == Eigen::Matrix3d::Identity());
  CHECK(opencv_from_axes("RUB") == Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
  // ROS body: x forward, y left, z up.
  const Eigen::Matrix3d flu = opencv_from_axes("FLU");
  CHECK(flu * Eigen::Vector3d(1, 0, 0) == Eigen::Vector3d(0, 0, 1));
  CHECK(flu * Eigen::Vector3d(0, 1, 0) == Eigen::Vector3d(-1, 0, 0));
  CHECK(flu * Eigen::Vector3d(0, 0, 1) == Eigen::Vector3d(0, -1, 0));
  CHECK(opencv_from_axes("RUF").determinant() == Approx(-1));  // Unity is left-handed
  CHECK_THROWS_AS(opencv_from_axes("RRF"), DataError);
  CHECK_THROWS_AS(opencv_from_axes("XYZ"), DataError);
  CHECK_THROWS_AS(opencv_from_axes("RD"), DataError);
}

TEST_CASE("geometry: OpenGL poses become OpenCV world_from_cam", "[framework][geometry]") {
  // An OpenGL camera at the origin looks down world -z; a point 1 m ahead of it, (0, 0, 1) in
  // OpenCV camera axes, is at world (0, 0, -1).
  PoseConvention gl;
  gl.camera_axes = "RUB";
  const Eigen::Matrix4d cv = to_opencv_world_from_cam(Eigen::Matrix4d::Identity(), gl);
  const Eigen::Vector4d ahead = cv * Eigen::Vector4d(0, 0, 1, 1);
  CHECK((ahead.head<3>() - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);

  std::mt19937_64 rng(7);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix4d p = pose(random_rotation(rng), Eigen::Vector3d::Random());
    const Eigen::Matrix4d a = to_opencv_world_from_cam(p, gl);
    CHECK(is_rotation(a.topLeftCorner<3, 3>()));
    // The same pose stored as cam_from_world converts to the same result.
    PoseConvention inverse = gl;
    inverse.world_from_cam = false;
    CHECK((to_opencv_world_from_cam(invert_rigid(p), inverse) - a).norm() < 1e-9);
    // Converting to OpenGL axes again (M^T) composes to the identity change.
    const Eigen::Matrix3d back = a.topLeftCorner<3, 3>() * opencv_from_axes("RUB");
    CHECK((back - p.topLeftCorner<3, 3>()).norm() < 1e-12);
    CHECK((invert_rigid(p) * p - Eigen::Matrix4d::Identity()).norm() < 1e-12);
  }
}

TEST_CASE("geometry: units and handedness of the world", "[framework][geometry]") {
  PoseConvention mm;
  mm.metres_per_unit = 0.001;
  const Eigen::Matrix4d p = pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1000, -500, 250));
  CHECK((to_opencv_world_from_cam(p, mm).topRightCorner<3, 1>() - Eigen::Vector3d(1, -0.5, 0.25)).norm() < 1e-12);
  // A left-handed camera frame needs a left-handed world change to give a rotation.
  PoseConvention unity;
  unity.camera_axes = "RUF";
  CHECK_THROWS_AS(to_opencv_world_from_cam(p, unity), DataError);
  unity.world_change = Eigen::Vector3d(1, 1, -1).asDiagonal();
  CHECK(is_rotation(to_opencv_world_from_cam(p, unity).topLeftCorner<3, 3>()));
  Eigen::Matrix4d bad = p;
  bad(0, 3) = std::nan("");
  CHECK_THROWS_AS(to_opencv_world_from_cam(bad, mm), DataError);
}

TEST_CASE("geometry: trajectories relative to their first pose", "[framework][geometry]") {
  std::mt19937_64 rng(3);
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(pose(random_rotation(rng), Eigen::Vector3d::Random()));
  const auto rel = relative_to_first(poses);
  CHECK(rel[0] == Eigen::Matrix4d::Identity());
  for (size_t i = 0; i < poses.size(); ++i) CHECK((poses[0] * rel[i] - poses[i]).norm() < 1e-12);
}

TEST_CASE("geometry: Umeyama recovers a known Sim(3) and SE(3)", "[framework][geometry]") {
  std::mt19937_64 rng(11);
  const Eigen::Matrix3Xd src = Eigen::Matrix3Xd::Random(3, 40);
  Sim3 truth;
  truth.scale = 2.5;
  truth.rotation = random_rotation(rng);
  truth.translation = Eigen::Vector3d(0.3, -1.2, 4.0);
  Eigen::Matrix3Xd dst(3, src.cols());
  for (int i = 0; i < src.cols(); ++i) dst.col(i) = truth.apply(src.col(i));

  const Sim3 sim = umeyama_alignment(src, dst, /*with_scale=*/true);
  CHECK(sim.scale == Approx(2.5).margin(1e-12));
  CHECK((sim.rotation - truth.rotation).norm() < 1e-10);
  CHECK((sim.translation - truth.translation).norm() < 1e-10);

  const Sim3 se3 = umeyama_alignment(src, dst, /*with_scale=*/false);
  CHECK(se3.scale == 1.0);
  CHECK((se3.rotation - truth.rotation).norm() < 1e-10);  // rotation is scale-independent

  // A mirrored target: the best proper rotation, never a reflection (the S = diag(1,1,-1) case).
  Eigen::Matrix3Xd mirrored = src;
  mirrored.row(2) *= -1;
  CHECK(is_rotation(umeyama_alignment(src, mirrored, true).rotation));

  CHECK_THROWS_AS(umeyama_alignment(src.leftCols(2), dst.leftCols(2), true), DataError);
  CHECK_THROWS_AS(umeyama_alignment(Eigen::Matrix3Xd::Ones(3, 5), dst.leftCols(5), true), DataError);
}
