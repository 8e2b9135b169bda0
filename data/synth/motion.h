#pragma once
// A head-mounted camera that walks and turns the way heads do, and eye gaze that fixates the
// scene's salient objects (design.md §4.3): walking with bob and sway between waypoints, pauses that
// look around, fast yaw turns led by the eyes, glances down at surfaces; fixations on visible
// salient objects (near the image centre more often) joined by saccades, smooth pursuit while
// moving, and invalid stretches (blinks, tracking loss); with `handling`, now and then an object
// held low in view that the eyes then mostly fixate (held_object.h).

#include "data/synth/held_object.h"
#include "data/synth/scene.h"
#include "framework/modality/intrinsics.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace egom2p::data::synth {

/// GazeSample::object while the eyes fixate the object in the wearer's hand.
constexpr int32_t kHeldObject = -2;

struct GazeSample {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // fixated world point
  int32_t object = -1;  // fixated salient object, kHeldObject, -1 for a scene point or during a saccade
  bool valid = false;   // false during blinks and tracking loss
  bool saccade = false;
};

struct Motion {
  std::vector<Eigen::Matrix4d> world_from_cam;  // OpenCV camera axes
  std::vector<GazeSample> gaze;
  std::vector<HeldObject> held;  // per frame; never in view when handling is 0
};

/// `frames` samples at `fps` for a scene and seed; intrinsics bound the visibility tests.
/// `handling`: the share of the time a hand holds an object in view, which the gaze then mostly
/// fixates while the head faces the walking direction, tilted down (0: never; the motion is then
/// the same as without hands).
Motion simulate_motion(const Scene& scene, int64_t frames, double fps, const PinholeIntrinsics& k, uint64_t seed,
                       double handling = 0);

/// world_from_cam in OpenCV axes of a head at `eye` with yaw (about world y, 0 = looking
/// along +z), pitch (positive up) and roll, radians.
Eigen::Matrix4d head_pose(const Eigen::Vector3d& eye, double yaw, double pitch, double roll);

}  // namespace egom2p::data::synth
