#pragma once
// 4D reconstruction from depth video and camera poses (design.md §10): per-frame points
// back-projected through the clip's pinhole intrinsics and moved into the first frame's world
// by the camera-to-world pose (OpenCV axes), coloured by the rgb frame, and written as PLY
// (opens in MeshLab / Open3D).

#include "framework/modality/intrinsics.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::data {

struct ColouredPoint {
  float x, y, z;
  uint8_t r, g, b;
};

/// depth_m: CV_32FC1 metres (<= 0 or non-finite: no point); rgb: RGB8 of the same size or
/// empty (grey points). Every `stride`-th pixel in each direction. Intrinsics are scaled when
/// the depth map's size differs from theirs.
std::vector<ColouredPoint> backproject(const cv::Mat& depth_m, const cv::Mat& rgb, const PinholeIntrinsics& k,
                                       const Eigen::Matrix4d& world_from_cam, int stride = 1);

/// Binary little-endian PLY (x y z float, red green blue uchar), written atomically.
void write_ply(const std::string& path, const std::vector<ColouredPoint>& points);
/// Reads what write_ply writes (binary little-endian x y z float, red green blue uchar);
/// DataError naming the file for any other layout or a short file.
std::vector<ColouredPoint> read_ply(const std::string& path);

}  // namespace egom2p::data
