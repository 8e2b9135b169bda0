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

namespace {
/// The simulated wearer, frame by frame: the body walks between waypoints and pauses, the eyes
/// fixate salient objects (or the one in hand) with saccades, blinks and tracking losses, and the
/// head follows the eyes. Every draw comes from one stream in a fixed order, so a seed is a motion.
class MotionSimulator {
 public:
  MotionSimulator(const Scene& scene, double fps, const PinholeIntrinsics& k, uint64_t seed, double handling);
  void step(Motion& m);

 private:
  Eigen::Vector2d waypoint() {
    return Eigen::Vector2d(lo_x_ + (hi_x_ - lo_x_) * u_(rng_), lo_z_ + (hi_z_ - lo_z_) * u_(rng_));
  }
  bool walk();  // true while walking this frame
  void move_gaze(const Eigen::Vector3d& eye, const HeldObject& held);
  void choose_saccade(const Eigen::Vector3d& eye, const Eigen::Matrix4d& current, const HeldObject& held);
  void blink_and_lose_tracking();
  void turn_head(const Eigen::Vector3d& eye, bool walking);

  const Scene& scene_;
  const PinholeIntrinsics& k_;
  const double dt_;
  std::mt19937_64 rng_;
  HandlingEpisodes hands_;
  std::uniform_real_distribution<double> u_{0, 1};
  const std::vector<int32_t> salient_;
  double lo_x_, hi_x_, lo_z_, hi_z_;  // where the wearer walks
  bool held_was_up_ = false;
  Eigen::Vector2d pos_, goal_;
  double body_yaw_ = 0, head_yaw_ = 0, head_pitch_ = -0.15, head_roll_ = 0;
  double eye_height_ = 0, speed_ = 0, step_hz_ = 0;
  double walk_phase_ = 0, pause_left_ = 0;
  GazeSample gaze_;
  double fixation_left_ = 0, saccade_left_ = 0, blink_left_ = 0, loss_left_ = 0, next_blink_ = 0;
  Eigen::Vector3d saccade_from_, saccade_to_;
  int32_t saccade_object_ = -1;
  double loss_rate_ = 0;
};

MotionSimulator::MotionSimulator(const Scene& scene, double fps, const PinholeIntrinsics& k, uint64_t seed,
                                 double handling)
    : scene_(scene),
      k_(k),
      dt_(1.0 / fps),
      rng_(seed),
      // Its own stream, so that handling 0 leaves every other draw (and so the motion) unchanged.
      hands_(handling, fps, seed ^ 0x68616E6473ull),
      salient_(scene.salient_objects()),
      lo_x_(scene.walk_margin),
      hi_x_(scene.size.x() - scene.walk_margin),
      lo_z_(scene.walk_margin),
      hi_z_(scene.size.z() - scene.walk_margin) {
  pos_ = waypoint();
  goal_ = waypoint();
  body_yaw_ = yaw_of(Eigen::Vector3d(goal_.x() - pos_.x(), 0, goal_.y() - pos_.y()));
  head_yaw_ = body_yaw_;
  eye_height_ = 1.5 + 0.25 * u_(rng_);
  speed_ = 0.8 + 0.5 * u_(rng_);
  step_hz_ = 1.7 + 0.4 * u_(rng_);
  gaze_.target = Eigen::Vector3d(pos_.x(), eye_height_, pos_.y()) +
                 3.0 * Eigen::Vector3d(std::sin(body_yaw_), -0.2, std::cos(body_yaw_));
  next_blink_ = 1 + 4 * u_(rng_);
  saccade_from_ = saccade_to_ = gaze_.target;
  loss_rate_ = u_(rng_) < 0.3 ? 0.05 : 0.0;  // some recordings lose tracking now and then
}

// Walk to the goal, pause sometimes, then turn to a new goal.
bool MotionSimulator::walk() {
  const Eigen::Vector2d to_goal = goal_ - pos_;
  if (pause_left_ > 0) {
    pause_left_ -= dt_;
  } else if (to_goal.norm() < 0.15) {
    goal_ = waypoint();
    if (u_(rng_) < 0.5) pause_left_ = 0.5 + 1.5 * u_(rng_);
  } else {
    const double want = yaw_of(Eigen::Vector3d(to_goal.x(), 0, to_goal.y()));
    const double turn = wrap(want - body_yaw_);
    const double max_turn = 3.0 * dt_;  // ~170 deg/s: fast turns
    body_yaw_ = wrap(body_yaw_ + std::clamp(turn, -max_turn, max_turn));
    if (std::abs(turn) < 0.6) {  // walks once roughly facing the goal
      const double step = std::min(speed_ * dt_ * (1 - std::abs(turn) / 0.6 * 0.5), to_goal.norm());
      pos_ += step * Eigen::Vector2d(std::sin(body_yaw_), std::cos(body_yaw_));
      return true;
    }
  }
  return false;
}

// Fixations on visible salient objects or the held one, and the saccades between them.
void MotionSimulator::move_gaze(const Eigen::Vector3d& eye, const HeldObject& held) {
  const Eigen::Matrix4d current = head_pose(eye, head_yaw_, head_pitch_, head_roll_);
  if (held.up && !held_was_up_) fixation_left_ = 0;  // the hand comes up: the eyes go to it
  held_was_up_ = held.up;
  if (saccade_left_ > 0) {
    saccade_left_ -= dt_;
    const double a = std::clamp(1 - saccade_left_ / 0.05, 0.0, 1.0);
    gaze_.target = saccade_from_ + a * (saccade_to_ - saccade_from_);
    gaze_.object = -1;
    gaze_.saccade = true;
    if (saccade_left_ <= 0) {
      gaze_.target = saccade_to_;
      gaze_.object = saccade_object_;
      gaze_.saccade = false;
    }
    return;
  }
  fixation_left_ -= dt_;
  const bool lost_target =
      (gaze_.object >= 0 && !visible(scene_, current, k_, gaze_.target, gaze_.object, 0.05 * k_.width)) ||
      (gaze_.object == kHeldObject && !held.up);
  if (fixation_left_ <= 0 || lost_target) choose_saccade(eye, current, held);
}

// The next target: mostly the object in hand when one is up, else visible salient objects,
// weighted toward the image centre and toward the walking direction (the eyes lead head turns).
void MotionSimulator::choose_saccade(const Eigen::Vector3d& eye, const Eigen::Matrix4d& current,
                                     const HeldObject& held) {
  std::vector<double> weights;
  std::vector<int32_t> candidates;
  const Eigen::Vector3d heading(std::sin(body_yaw_), 0, std::cos(body_yaw_));
  for (int32_t id : salient_) {
    const Eigen::Vector3d c = scene_.objects[static_cast<size_t>(id)].center.cast<double>();
    const Eigen::Matrix4d wide = head_pose(eye, 0.5 * (head_yaw_ + body_yaw_), head_pitch_, 0);
    if (!visible(scene_, current, k_, c, id, 0.02 * k_.width) && !visible(scene_, wide, k_, c, id, 0.02 * k_.width))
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
  saccade_from_ = gaze_.target;
  if (gaze_.object == kHeldObject) gaze_.object = -1;  // not pursued any more: it may be going down
  if (held.up && u_(rng_) < 0.85) {
    saccade_to_ = held.in_world(current);
    saccade_object_ = kHeldObject;
  } else if (!candidates.empty() && u_(rng_) < 0.9) {
    std::discrete_distribution<size_t> pick(weights.begin(), weights.end());
    saccade_object_ = candidates[pick(rng_)];
    saccade_to_ = scene_.objects[static_cast<size_t>(saccade_object_)].center.cast<double>();
  } else {  // no salient object in view: a surface point near the image centre
    const Eigen::Vector3d view =
        current.block<3, 3>(0, 0) * Eigen::Vector3d(0.2 * (u_(rng_) - 0.5), 0.2 * (u_(rng_) - 0.5), 1);
    const Hit hit = scene_.intersect(eye.cast<float>(), view.cast<float>());
    saccade_to_ = eye + (hit.object >= 0 ? hit.t : 2.0) * view;
    saccade_object_ = -1;
  }
  fixation_left_ = 0.25 + 0.7 * u_(rng_) + (saccade_object_ == kHeldObject ? 0.6 : 0.0);  // longer on the held one
  saccade_left_ = 0.05;
}

// Blinks every few seconds, occasional tracking loss.
void MotionSimulator::blink_and_lose_tracking() {
  next_blink_ -= dt_;
  if (next_blink_ <= 0) {
    blink_left_ = 0.1 + 0.2 * u_(rng_);
    next_blink_ = 2 + 4 * u_(rng_);
  }
  if (loss_left_ <= 0 && u_(rng_) < loss_rate_ * dt_) loss_left_ = 0.5 + 1.0 * u_(rng_);
  blink_left_ -= dt_;
  loss_left_ -= dt_;
  gaze_.valid = blink_left_ <= 0 && loss_left_ <= 0;
}

// The head follows the eyes: yaw toward the gaze within +-50 deg of the body, pitch part way.
void MotionSimulator::turn_head(const Eigen::Vector3d& eye, bool walking) {
  const Eigen::Vector3d to_gaze = gaze_.target - eye;
  const double gaze_yaw = yaw_of(to_gaze), gaze_pitch = pitch_of(to_gaze);
  // Looking at the object in hand, the head faces the walking direction, tilted down (the
  // object moves with the head, so turning toward it would never end).
  const bool on_held = gaze_.object == kHeldObject || (gaze_.saccade && saccade_object_ == kHeldObject);
  const double yaw_goal = on_held ? body_yaw_ : body_yaw_ + std::clamp(wrap(gaze_yaw - body_yaw_) * 0.7, -0.9, 0.9);
  const double pitch_goal = on_held ? -0.35 : std::clamp(-0.1 + 0.6 * (gaze_pitch + 0.1), -0.8, 0.3);
  const double follow = 1 - std::exp(-dt_ / 0.15);  // the head lags the eyes by ~150 ms
  head_yaw_ = wrap(head_yaw_ + follow * wrap(yaw_goal - head_yaw_));
  head_pitch_ += follow * (pitch_goal - head_pitch_);
  head_roll_ = walking ? 0.02 * std::sin(0.5 * walk_phase_) : 0.0;
}

void MotionSimulator::step(Motion& m) {
  const bool walking = walk();
  if (walking) walk_phase_ += 2 * kPi * step_hz_ * dt_;
  const double bob = walking ? 0.025 * std::sin(walk_phase_) : 0.0;
  const double sway = walking ? 0.012 * std::sin(0.5 * walk_phase_) : 0.0;
  const Eigen::Vector3d eye(pos_.x() + sway * std::cos(body_yaw_), eye_height_ + bob,
                            pos_.y() - sway * std::sin(body_yaw_));
  const HeldObject held = hands_.step();
  move_gaze(eye, held);
  blink_and_lose_tracking();
  turn_head(eye, walking);
  m.world_from_cam.push_back(
      head_pose(eye, head_yaw_, head_pitch_ + (walking ? 0.01 * std::sin(walk_phase_) : 0.0), head_roll_));
  if (gaze_.object == kHeldObject)
    gaze_.target = held.in_world(m.world_from_cam.back());  // pursuit: it moves with the head
  m.gaze.push_back(gaze_);
  m.held.push_back(held);
}
}  // namespace

Motion simulate_motion(const Scene& scene, int64_t frames, double fps, const PinholeIntrinsics& k, uint64_t seed,
                       double handling) {
  MotionSimulator simulator(scene, fps, k, seed, handling);
  Motion m;
  for (int64_t i = 0; i < frames; ++i) simulator.step(m);
  return m;
}

}  // namespace egom2p::data::synth
