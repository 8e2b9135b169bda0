#pragma once
// The trajectory files evo reads besides TUM (adapter_util.h): KITTI pose files and EuRoC MAV
// ground-truth CSVs, with evo's conventions (file_interface.py). Neither is converted: KITTI
// poses are already camera-to-world in OpenCV axes; EuRoC's are the body (IMU) in its world.

#include "data/adapters/adapter_util.h"
#include "framework/modality/recording.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace egom2p::data {

/// KITTI: 12 numbers a line, the row-major [R | t] of a world_from_cam pose; no timestamps
/// (poses pair by line index). DataError naming the file and line for another count of numbers
/// or a non-finite value.
std::vector<Eigen::Matrix4d> read_kitti_poses(const std::string& path);

/// EuRoC `state_groundtruth_estimate0/data.csv`: `timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y,
/// q_z, ...` (the quaternion w first; later columns ignored), times in seconds. Timestamps must
/// increase (repeats: as `repeated` says).
PoseStream read_euroc_trajectory(const std::string& path, RepeatedTimes repeated = RepeatedTimes::kDrop);

/// Which files `egom2p metrics cam --format` takes, as evo_ape's subcommands: tum (both TUM),
/// kitti (both KITTI, paired by line), euroc (ground truth EuRoC, estimate TUM).
enum class TrajectoryFormat { kTum, kKitti, kEuroc };
/// "tum" | "kitti" | "euroc"; UsageError otherwise.
TrajectoryFormat parse_trajectory_format(const std::string& name);

}  // namespace egom2p::data
