// The camera's motion coding (modalities.cam.token_coding: motion) on trajectories with known motions.
#include "modalities/cam/cam_motion_coding.h"
#include "framework/config/config.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/util/geometry.h"

#include <ATen/ATen.h>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>

namespace {

constexpr double kPi = 3.14159265358979323846;

// [1, frames, 9] of world_from_cam poses.
at::Tensor nine_of(const std::vector<Eigen::Matrix4d>& poses) {
  at::Tensor out = at::empty({1, static_cast<int64_t>(poses.size()), 9}, at::kDouble);
  for (size_t i = 0; i < poses.size(); ++i) {
    const egom2p::geometry::Vector9d v = egom2p::geometry::pose_to_9d(poses[i]);
    for (int c = 0; c < 9; ++c) out[0][static_cast<int64_t>(i)][c] = v[c];
  }
  return out;
}

// A walk relative to its first frame that turns, pitches, rolls and bobs.
std::vector<Eigen::Matrix4d> curvy_walk(int n) {
  std::vector<Eigen::Matrix4d> out;
  for (int i = 0; i < n; ++i) {
    const double s = i / 30.0;
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
    p.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(0.9 * s, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.2 * std::sin(3 * s), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.05 * s, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    p.topRightCorner<3, 1>() = Eigen::Vector3d(0.4 * std::sin(s), 0.03 * std::sin(8 * s), 1.2 * s);
    out.push_back(p);
  }
  return out;
}

}  // namespace

TEST_CASE(
    "cam motion coding: poses -> motions -> poses is the identity, and the first motion of a relative "
    "trajectory is zero",
    "[unit][cam]") {
  const egom2p::cam::MotionCoding coding(30);
  const at::Tensor poses = nine_of(curvy_walk(60));
  const at::Tensor motions = coding.to_coded(poses);
  CHECK(motions.sizes() == poses.sizes());
  CHECK(motions[0][0].abs().max().item<double>() < 1e-12);
  CHECK((coding.from_coded(motions) - poses).abs().max().item<double>() < 1e-9);
  // Per-second rates: a motion's translation is the step, in the camera's axes, times the rate.
  const at::Tensor t = poses[0].narrow(-1, 6, 3);
  const at::Tensor steps = (t.narrow(0, 1, 59) - t.narrow(0, 0, 59)).norm(2, -1) * 30;
  CHECK((motions[0].narrow(0, 1, 59).narrow(-1, 6, 3).norm(2, -1) - steps).abs().max().item<double>() < 1e-9);
  CHECK(steps.mean().item<double>() > 1.2);  // about 1.3 m/s, the size of the poses' entries
}

TEST_CASE("cam motion coding: a constant motion is a constant code, and integrates to a circle", "[unit][cam]") {
  // 1.5 m/s forward (camera z) while turning 6 degrees a frame about the camera's y: after 60
  // frames the camera is back where it started, facing the same way.
  const double step = 2 * kPi / 60, speed = 1.5, rate = 30;
  Eigen::Matrix4d delta = Eigen::Matrix4d::Identity();
  delta.topLeftCorner<3, 3>() = Eigen::AngleAxisd(step, Eigen::Vector3d::UnitY()).toRotationMatrix();
  delta(2, 3) = speed / rate;
  std::vector<Eigen::Matrix4d> poses{Eigen::Matrix4d::Identity()};
  for (int i = 1; i <= 60; ++i) poses.push_back(poses.back() * delta);
  const egom2p::cam::MotionCoding coding(rate);
  const at::Tensor motions = coding.to_coded(nine_of(poses));
  // r00 - 1, r20 (= -sin), and t_z as rates; every other entry 0.
  const at::Tensor expected =
      at::tensor({std::cos(step) - 1, 0.0, -std::sin(step), 0.0, 0.0, 0.0, 0.0, 0.0, speed / rate}, at::kDouble) * rate;
  for (int64_t i = 1; i <= 60; ++i) CHECK((motions[0][i] - expected).abs().max().item<double>() < 1e-9);
  at::Tensor constant = expected.expand({1, 61, 9}).clone();
  constant[0][0].zero_();
  const at::Tensor back = coding.from_coded(constant);
  CHECK((back[0][60] - nine_of({Eigen::Matrix4d::Identity()})[0][0]).abs().max().item<double>() < 1e-9);
  // Half-way round: the far side of the circle, 2 r from the start (r = step length / (2 sin(step / 2))).
  const double radius = speed / rate / (2 * std::sin(step / 2));
  CHECK(back[0][30].narrow(0, 6, 3).norm().item<double>() == Approx(2 * radius).epsilon(1e-9));
}

TEST_CASE("cam motion coding: noisy motions still decode to true rotations, a wrong shape is refused", "[unit][cam]") {
  const egom2p::cam::MotionCoding coding(30);
  at::manual_seed(3);
  const at::Tensor back = coding.from_coded(at::randn({2, 60, 9}, at::kDouble));
  const at::Tensor r = egom2p::cam::rotation_from_6d(back.narrow(-1, 0, 6));
  const at::Tensor gram = r.transpose(-1, -2).matmul(r) - at::eye(3, at::kDouble);
  CHECK(gram.abs().max().item<double>() < 1e-9);
  CHECK((egom2p::cam::rotation_to_6d(r) - back.narrow(-1, 0, 6)).abs().max().item<double>() < 1e-9);
  CHECK_THROWS_WITH(coding.to_coded(at::zeros({60, 9})), Catch::Contains("expected poses [B, T, 9], got [60, 9]"));
}

TEST_CASE("cam: modalities.cam.token_coding picks the tokenizer's coding", "[unit][cam]") {
  // A fresh tokenizer's decode is noise; through the motion coding the noise is integrated into
  // poses, whose 6D are exact rotations. The paper's pose coding returns the noise as it is.
  const auto decoded_6d = [](const std::string& coding) {
    egom2p::Config config = egom2p::load_config("", {"modalities.cam.token_coding=" + coding});
    const auto tokenizer = config.modality("cam").make_tokenizer();
    tokenizer->eval();
    return tokenizer->decode(at::randint(0, 256, {2, 30}, at::kLong)).narrow(-1, 0, 6).to(at::kDouble);
  };
  const auto column_norm_error = [](const at::Tensor& six) {
    return (six.narrow(-1, 0, 3).norm(2, -1) - 1).abs().max().item<double>();
  };
  CHECK(column_norm_error(decoded_6d("motion")) < 1e-5);
  CHECK(column_norm_error(decoded_6d("pose")) > 1e-2);
  CHECK_THROWS_WITH(egom2p::load_config("", {"modalities.cam.token_coding=velocity"}),
                    Catch::Contains("token_coding") && Catch::Contains("motion"));
}
