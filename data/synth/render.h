#pragma once
// CPU ray casting of a synthetic scene: RGB (sRGB 8-bit), metric z-depth and object ids.

#include "data/synth/scene.h"
#include "framework/modality/intrinsics.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace egom2p::data::synth {

struct Frame {
  cv::Mat rgb;     // CV_8UC3, R first
  cv::Mat depth;   // CV_32FC1, metres along the optical axis (z), 0 = no surface
  cv::Mat object;  // CV_32SC1, index into scene.objects, -1 = none
};

/// Pinhole intrinsics of a width x height image with the given horizontal field of view.
PinholeIntrinsics intrinsics_for(int64_t width, int64_t height, double hfov_deg);

/// Renders the scene seen by a camera with pose world_from_cam (OpenCV axes: x right, y down,
/// z forward). Lambertian shading with the scene's point lights; no anti-aliasing.
Frame render(const Scene& scene, const Eigen::Matrix4d& world_from_cam, const PinholeIntrinsics& k);

}  // namespace egom2p::data::synth
