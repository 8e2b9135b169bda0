#pragma once
// Pinhole camera intrinsics, shared by dataset adapters, curation and the clip format.

#include <cstdint>

namespace egom2p {

/// Pinhole intrinsics in pixels of an image of width x height (pixel centres at integer
/// coordinates, as OpenCV: the image spans [-0.5, width - 0.5]).
struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int64_t width = 0, height = 0;
};

}  // namespace egom2p
