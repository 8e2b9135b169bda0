#include "data/synth/motion.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>

namespace egom2p::data::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

double yaw_of(const Eigen::Vector3d& d) { return std::atan2(d.x(), d.z()); }
double pitch_of(const Eigen::Vector3d& d) { return std::atan2(d.y(), std::hypot(d.x(), d.z())); }

// Whether `target` is seen from pose: in front, inside the (slightly widened) image, unoccluded.
bool visible(const Scene& scene, const Eigen::Matrix4d& pose, const PinholeIntrinsics& k, const Eigen::Vector3d& target,
             int32_t object, double margin) {
  const Eigen::Vector3d c = (pose.inverse() * target.homogeneous()).head<3>();
  if (c.z() < 0.2) return false;
  const double u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
  if (u < -margin || u > k.width - 1 + margin || v < -margin || v > k.height - 1 + margin) return false;
  const Eigen::Vector3f o = pose.topRightCorner<3, 1>().cast<float>();
  const Eigen::Vector3f d = (target - pose.topRightCorner<3, 1>()).cast<float>();
  const Hit hit = scene.intersect(o, d, 1e-4f, 1.02f);
  return hit.object == object || hit.object < 0;
}

}  // namespace

Eigen::Matrix4d head_pose(const Eigen::Vector3d& eye, double yaw, double pitch, double roll) {
  // Forward f, right r, down = f x r ... in world y-up: forward from yaw/pitch.
  const Eigen::Vector3d forward(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  Eigen::Vector3d right = Eigen::Vector3d(0, 1, 0).cross(forward).normalized() * -1.0;  // x right of the viewer
  right = Eigen::AngleAxisd(roll, forward) * right;
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p.block<3, 1>(0, 0) = right;
  p.block<3, 1>(0, 1) = down;
  p.block<3, 1>(0, 2) = forward;
  p.block<3, 1>(0, 3) = eye;
  return p;
}

Motion simulate_motion(const Scene& scene, int64_t frames, double fps, const PinholeIntrinsics& k, uint64_t seed,
                       double handling) {
  std::mt19937_64 rng(seed);
  // Its own stream, so that handling 0 leaves every other draw (and so the motion) unchanged.
  HandlingEpisodes hands(handling, fps, seed ^ 0x68616E6473ull);
  bool held_was_up = false;
  std::uniform_real_distribution<double> u(0, 1);
  const double dt = 1.0 / fps;
  const double lo_x = scene.walk_margin, hi_x = scene.size.x() - scene.walk_margin;
  const double lo_z = scene.walk_margin, hi_z = scene.size.z() - scene.walk_margin;
  auto waypoint = [&] { return Eigen::Vector2d(lo_x + (hi_x - lo_x) * u(rng), lo_z + (hi_z - lo_z) * u(rng)); };
  const std::vector<int32_t> salient = scene.salient_objects();

  Motion m;
  Eigen::Vector2d pos = waypoint(), goal = waypoint();
  double body_yaw = yaw_of(Eigen::Vector3d(goal.x() - pos.x(), 0, goal.y() - pos.y()));
  double head_yaw = body_yaw, head_pitch = -0.15, head_roll = 0;
  const double eye_height = 1.5 + 0.25 * u(rng);
  const double speed = 0.8 + 0.5 * u(rng), step_hz = 1.7 + 0.4 * u(rng);
  double walk_phase = 0, pause_left = 0;

  GazeSample gaze;
  gaze.target = Eigen::Vector3d(pos.x(), eye_height, pos.y()) +
                3.0 * Eigen::Vector3d(std::sin(body_yaw), -0.2, std::cos(body_yaw));
  double fixation_left = 0, saccade_left = 0, blink_left = 0, loss_left = 0;
  double next_blink = 1 + 4 * u(rng);
  Eigen::Vector3d saccade_from = gaze.target, saccade_to = gaze.target;
  int32_t saccade_object = -1;
  const double loss_rate = u(rng) < 0.3 ? 0.05 : 0.0;  // some recordings lose tracking now and then

  for (int64_t i = 0; i < frames; ++i) {
    // ---- body: walk to the goal, pause sometimes, then turn to a new goal ----
    const Eigen::Vector2d to_goal = goal - pos;
    bool walking = false;
    if (pause_left > 0) {
      pause_left -= dt;
    } else if (to_goal.norm() < 0.15) {
      goal = waypoint();
      if (u(rng) < 0.5) pause_left = 0.5 + 1.5 * u(rng);
    } else {
      const double want = yaw_of(Eigen::Vector3d(to_goal.x(), 0, to_goal.y()));
      const double turn = wrap(want - body_yaw);
      const double max_turn = 3.0 * dt;  // ~170 deg/s: fast turns
      body_yaw = wrap(body_yaw + std::clamp(turn, -max_turn, max_turn));
      if (std::abs(turn) < 0.6) {  // walks once roughly facing the goal
        const double step = std::min(speed * dt * (1 - std::abs(turn) / 0.6 * 0.5), to_goal.norm());
        pos += step * Eigen::Vector2d(std::sin(body_yaw), std::cos(body_yaw));
        walking = true;
      }
    }
    if (walking) walk_phase += 2 * kPi * step_hz * dt;
    const double bob = walking ? 0.025 * std::sin(walk_phase) : 0.0;
    const double sway = walking ? 0.012 * std::sin(0.5 * walk_phase) : 0.0;
    const Eigen::Vector3d eye(pos.x() + sway * std::cos(body_yaw), eye_height + bob,
                              pos.y() - sway * std::sin(body_yaw));

    // ---- gaze: fixations on visible salient objects or the held one, saccades, blinks ----
    const Eigen::Matrix4d current = head_pose(eye, head_yaw, head_pitch, head_roll);
    const HeldObject held = hands.step();
    if (held.up && !held_was_up) fixation_left = 0;  // the hand comes up: the eyes go to it
    held_was_up = held.up;
    if (saccade_left > 0) {
      saccade_left -= dt;
      const double a = std::clamp(1 - saccade_left / 0.05, 0.0, 1.0);
      gaze.target = saccade_from + a * (saccade_to - saccade_from);
      gaze.object = -1;
      gaze.saccade = true;
      if (saccade_left <= 0) {
        gaze.target = saccade_to;
        gaze.object = saccade_object;
        gaze.saccade = false;
      }
    } else {
      fixation_left -= dt;
      const bool lost_target =
          (gaze.object >= 0 && !visible(scene, current, k, gaze.target, gaze.object, 0.05 * k.width)) ||
          (gaze.object == kHeldObject && !held.up);
      if (fixation_left <= 0 || lost_target) {
        // Next target: visible salient objects, weighted toward the image centre and toward the
        // walking direction (the eyes lead head turns).
        std::vector<double> weights;
        std::vector<int32_t> candidates;
        const Eigen::Vector3d heading(std::sin(body_yaw), 0, std::cos(body_yaw));
        for (int32_t id : salient) {
          const Eigen::Vector3d c = scene.objects[static_cast<size_t>(id)].center.cast<double>();
          const Eigen::Matrix4d wide = head_pose(eye, 0.5 * (head_yaw + body_yaw), head_pitch, 0);
          if (!visible(scene, current, k, c, id, 0.02 * k.width) && !visible(scene, wide, k, c, id, 0.02 * k.width))
            continue;
          const Eigen::Vector3d d = (c - eye).normalized();
          const Eigen::Vector3d view = current.block<3, 1>(0, 2);
          const double off_centre = std::acos(std::clamp(d.dot(view), -1.0, 1.0));
          const double off_heading =
              std::acos(std::clamp(Eigen::Vector3d(d.x(), 0, d.z()).normalized().dot(heading), -1.0, 1.0));
          weights.push_back(std::exp(-off_centre * off_centre / (2 * 0.35 * 0.35)) +
                            0.5 * std::exp(-off_heading * off_heading / 0.2));
          candidates.push_back(id);
        }
        saccade_from = gaze.target;
        if (gaze.object == kHeldObject) gaze.object = -1;  // not pursued any more: it may be going down
        if (held.up && u(rng) < 0.85) {                    // mostly the object in hand
          saccade_to = held.in_world(current);
          saccade_object = kHeldObject;
        } else if (!candidates.empty() && u(rng) < 0.9) {
          std::discrete_distribution<size_t> pick(weights.begin(), weights.end());
          saccade_object = candidates[pick(rng)];
          const Object& ob = scene.objects[static_cast<size_t>(saccade_object)];
          saccade_to = ob.center.cast<double>();
        } else {  // no salient object in view: a surface point near the image centre
          const Eigen::Vector3d view =
              current.block<3, 3>(0, 0) * Eigen::Vector3d(0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), 1);
          const Hit hit = scene.intersect(eye.cast<float>(), view.cast<float>());
          saccade_to = eye + (hit.object >= 0 ? hit.t : 2.0) * view;
          saccade_object = -1;
        }
        fixation_left =
            0.25 + 0.7 * u(rng) + (saccade_object == kHeldObject ? 0.6 : 0.0);  // longer on the object in hand
        saccade_left = 0.05;
      }
    }
    // Blinks every few seconds, occasional tracking loss.
    next_blink -= dt;
    if (next_blink <= 0) {
      blink_left = 0.1 + 0.2 * u(rng);
      next_blink = 2 + 4 * u(rng);
    }
    if (loss_left <= 0 && u(rng) < loss_rate * dt) loss_left = 0.5 + 1.0 * u(rng);
    blink_left -= dt;
    loss_left -= dt;
    gaze.valid = blink_left <= 0 && loss_left <= 0;

    // ---- head follows the eyes: yaw toward the gaze within +-50 deg of the body, pitch part way ----
    const Eigen::Vector3d to_gaze = gaze.target - eye;
    const double gaze_yaw = yaw_of(to_gaze), gaze_pitch = pitch_of(to_gaze);
    // Looking at the object in hand, the head faces the walking direction, tilted down (the
    // object moves with the head, so turning toward it would never end).
    const bool on_held = gaze.object == kHeldObject || (gaze.saccade && saccade_object == kHeldObject);
    const double yaw_goal = on_held ? body_yaw : body_yaw + std::clamp(wrap(gaze_yaw - body_yaw) * 0.7, -0.9, 0.9);
    const double pitch_goal = on_held ? -0.35 : std::clamp(-0.1 + 0.6 * (gaze_pitch + 0.1), -0.8, 0.3);
    const double follow = 1 - std::exp(-dt / 0.15);  // the head lags the eyes by ~150 ms
    head_yaw = wrap(head_yaw + follow * wrap(yaw_goal - head_yaw));
    head_pitch += follow * (pitch_goal - head_pitch);
    head_roll = walking ? 0.02 * std::sin(0.5 * walk_phase) : 0.0;

    m.world_from_cam.push_back(
        head_pose(eye, head_yaw, head_pitch + (walking ? 0.01 * std::sin(walk_phase) : 0.0), head_roll));
    if (gaze.object == kHeldObject)
      gaze.target = held.in_world(m.world_from_cam.back());  // pursuit: it moves with the head
    m.gaze.push_back(gaze);
    m.held.push_back(held);
  }
  return m;
}

}  // namespace egom2p::data::synth
