#pragma once
// The gaze.csv and cam.csv layouts of a clip (design.md §4.1), shared by curation and the gaze/cam
// plugins so that both write exactly one format.

#include "framework/clips/stream_csv.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace egom2p::data {

/// x, y in [0, 1] (image coordinates, x right, y down), with a valid column.
const std::vector<std::string>& gaze_csv_columns();
/// r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz (row-major [R | t]), no valid column.
const std::vector<std::string>& cam_csv_columns();

StreamTable cam_table(const std::vector<double>& t, const std::vector<Eigen::Matrix4d>& world_from_cam);
/// Poses of a cam table; DataError naming `where` and the row when a rotation is not
/// orthonormal (tolerance 1e-4) or row 0 is not the identity (clips are relative to it).
std::vector<Eigen::Matrix4d> cam_poses(const StreamTable& table, const std::string& where);

}  // namespace egom2p::data
