#pragma once
// Hands and objects near the camera (design.md §4.3): now and then the wearer raises a hand holding a
// small, distinctly coloured object into the lower part of the view and looks at it, as egocentric
// gaze does during manipulation. The object moves with the head (it is held), so it is generated
// in camera coordinates and added to the scene per frame.

#include "data/synth/scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace egom2p::data::synth {

struct HeldObject {
  bool in_view = false;                              // the hand is raised, or being raised or lowered: it is rendered
  bool up = false;                                   // fully raised: the gaze may fixate the object
  Eigen::Vector3d in_cam = Eigen::Vector3d::Zero();  // the object's centre, OpenCV camera axes, metres
  Eigen::Vector3f albedo = Eigen::Vector3f::Zero();  // the object's colour (linear RGB)

  /// The object's centre, moved by `offset` (camera axes), in the world at the frame's pose.
  Eigen::Vector3d in_world(const Eigen::Matrix4d& world_from_cam,
                           const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) const {
    return world_from_cam.topLeftCorner<3, 3>() * (in_cam + offset) + world_from_cam.topRightCorner<3, 1>();
  }
};

/// Handling episodes of 1.5-4 s that fill `fraction` of the time on average, one frame per step().
/// With fraction 0 the hand never comes up and no random numbers are drawn.
class HandlingEpisodes {
 public:
  HandlingEpisodes(double fraction, double fps, uint64_t seed);
  HeldObject step();

 private:
  void start_gap();
  void start_episode();

  double fraction_, dt_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0, 1};
  bool active_ = false;
  double gap_left_ = 0, elapsed_ = 0, duration_ = 0, drift_phase_ = 0;
  Eigen::Vector3d rest_ = Eigen::Vector3d::Zero();  // where the object is held once raised
  Eigen::Vector3f albedo_ = Eigen::Vector3f::Zero();
};

/// The scene with the hand (a skin-coloured sphere) and its object (a box, self-lit like the
/// salient objects) added at the frame's pose; the scene unchanged when the hand is not in view.
Scene with_held_object(const Scene& scene, const HeldObject& held, const Eigen::Matrix4d& world_from_cam);

}  // namespace egom2p::data::synth
