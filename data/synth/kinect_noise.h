#pragma once
// A Kinect-v1-like depth noise model for the noisy-depth variant: axial noise growing with the
// square of depth, disparity quantization, no reading outside [0.5, 4.5] m, holes along depth
// edges, random dropout blobs and speckle. Curation's Kinect filters then clean it.

#include <opencv2/core/mat.hpp>

#include <cstdint>

namespace egom2p::data::synth {

/// Metres (CV_32FC1, 0 = none) -> noisy metres, deterministic for a seed.
cv::Mat kinect_noise(const cv::Mat& depth, uint64_t seed);

}  // namespace egom2p::data::synth
