#include "data/synth/held_object.h"

#include <algorithm>
#include <cmath>

namespace egom2p::data::synth {
namespace {
constexpr double kRaiseSeconds = 0.3;  // to bring the hand up from below the image, or lower it
constexpr double kMeanEpisode = 2.75;  // seconds: durations are uniform in 1.5-4
constexpr double kBelowView = 0.35;    // metres lower than the rest position: out of the image
}  // namespace

HandlingEpisodes::HandlingEpisodes(double fraction, double fps, uint64_t seed)
    : fraction_(fraction), dt_(1.0 / fps), rng_(seed) {
  if (fraction_ > 0) start_gap();
}

void HandlingEpisodes::start_gap() {
  // Exponential gaps whose mean makes episodes fill `fraction` of the time.
  const double mean_gap = kMeanEpisode * (1 - fraction_) / fraction_;
  gap_left_ = -mean_gap * std::log(std::max(1e-9, 1 - u_(rng_)));
  active_ = false;
}

void HandlingEpisodes::start_episode() {
  active_ = true;
  elapsed_ = 0;
  duration_ = 1.5 + 2.5 * u_(rng_);
  // In front of the chest and within reach: the lower half of the image, near its middle.
  rest_ = Eigen::Vector3d(-0.12 + 0.24 * u_(rng_), 0.08 + 0.1 * u_(rng_), 0.38 + 0.14 * u_(rng_));
  drift_phase_ = 6.283 * u_(rng_);
  albedo_ = hsv(static_cast<float>(u_(rng_)), 0.9f, 0.95f);  // as saturated as the salient objects
}

HeldObject HandlingEpisodes::step() {
  HeldObject h;
  if (fraction_ <= 0) return h;
  if (!active_) {
    gap_left_ -= dt_;
    if (gap_left_ > 0) return h;
    start_episode();
  }
  elapsed_ += dt_;
  if (elapsed_ >= duration_) {
    start_gap();
    return h;
  }
  // Raised over kRaiseSeconds, held with a slow drift of the hand, lowered over kRaiseSeconds.
  const double raise = std::min({1.0, elapsed_ / kRaiseSeconds, (duration_ - elapsed_) / kRaiseSeconds});
  const double drift = drift_phase_ + 2.0 * elapsed_;
  h.in_view = true;
  h.up = raise >= 1.0;
  h.in_cam =
      rest_ + Eigen::Vector3d(0.02 * std::sin(drift), 0.01 * std::sin(1.7 * drift) + (1 - raise) * kBelowView, 0);
  h.albedo = albedo_;
  return h;
}

Scene with_held_object(const Scene& scene, const HeldObject& held, const Eigen::Matrix4d& world_from_cam) {
  if (!held.in_view) return scene;
  Scene s = scene;
  // The camera's yaw about world y, so that the box turns with the head.
  const Eigen::Vector3d forward = world_from_cam.block<3, 1>(0, 2);
  const auto yaw = static_cast<float>(std::atan2(forward.x(), forward.z()));
  Object object;
  object.shape = Shape::kBox;
  object.center = held.in_world(world_from_cam).cast<float>();
  object.half = Eigen::Vector3f(0.04f, 0.03f, 0.04f);
  object.yaw = yaw;
  object.material.albedo = held.albedo;
  object.salient = true;
  object.name = "held object";
  Object hand;
  hand.shape = Shape::kSphere;
  // Under the object (camera y is down), a little behind it.
  hand.center = held.in_world(world_from_cam, Eigen::Vector3d(0.0, 0.055, 0.01)).cast<float>();
  hand.half = Eigen::Vector3f::Constant(0.05f);
  hand.material.albedo = Eigen::Vector3f(0.78f, 0.52f, 0.40f);
  hand.name = "hand";
  s.objects.push_back(object);
  s.objects.push_back(hand);
  return s;
}

}  // namespace egom2p::data::synth
