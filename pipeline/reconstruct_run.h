#pragma once
// 4D reconstruction of a clip (design.md §11): depth and camera predicted from the clip's rgb by
// a pretraining run (or taken from the clip); predicted relative depth made metric by the clip's
// own normalization or by a fit to the clip's depth. Each video frame's points are
// back-projected with the clip's intrinsics, placed by the camera pose of that instant, coloured
// by the rgb frame, and written as PLY, with a fused cloud of all frames.

#include "framework/config/config.h"

#include <c10/core/Device.h>

#include <cstdint>
#include <string>

namespace egom2p::pipeline {

struct ReconstructRequest {
  std::string checkpoint;                          // pretraining run folder; needed unless depth and cam are given
  std::string input, out;                          // a clip folder; the PLY folder
  std::string depth = "predict", cam = "predict";  // predict | given
  std::string metric = "clip";                     // clip (its normalization) | fit (to its depth)
  int stride = 1;                                  // every n-th pixel in each direction
  int64_t depth_steps = 6;
  double cfg = 2.0;
};

struct ReconstructResult {
  int64_t frames = 0, points = 0;      // frames written; points of the fused cloud
  double predict_s = 0, points_s = 0;  // rgb tokenization + model + detokenization; the clouds
};

/// `runtime_config` gives the modality formats when nothing is predicted. Errors name the clip
/// and what it lacks.
ReconstructResult reconstruct_clip(const ReconstructRequest& request, const Config& runtime_config, c10::Device device);

}  // namespace egom2p::pipeline
