#pragma once
// A head-mounted camera that walks and turns the way heads do, and eye gaze that fixates the
// scene's salient objects (DESIGN 4.3): walking with bob and sway between waypoints, pauses that
// look around, fast yaw turns led by the eyes, glances down at surfaces; fixations on visible
// salient objects (near the image centre more often) joined by saccades, smooth pursuit while
// moving, and invalid stretches (blinks, tracking loss).

#include "data/synth/scene.h"
#include "framework/intrinsics.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace egom2p::data::synth {

struct GazeSample {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // fixated world point
  int32_t object = -1;  // fixated salient object, -1 for a scene point or during a saccade
  bool valid = false;   // false during blinks and tracking loss
  bool saccade = false;
};

struct Motion {
  std::vector<Eigen::Matrix4d> world_from_cam;  // OpenCV camera axes
  std::vector<GazeSample> gaze;
};

/// `frames` samples at `fps` for a scene and seed; intrinsics bound the visibility tests.
Motion simulate_motion(const Scene& scene, int64_t frames, double fps, const PinholeIntrinsics& k, uint64_t seed);

/// world_from_cam in OpenCV axes of a head at `eye` with yaw (about world y, 0 = looking
/// along +z), pitch (positive up) and roll, radians.
Eigen::Matrix4d head_pose(const Eigen::Vector3d& eye, double yaw, double pitch, double roll);

}  // namespace egom2p::data::synth
