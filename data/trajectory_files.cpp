#include "data/trajectory_files.h"

#include "data/text_table.h"
#include "framework/runtime/error.h"

#include <fmt/format.h>

namespace egom2p::data {

std::vector<Eigen::Matrix4d> read_kitti_poses(const std::string& path) {
  TextTableOptions options;
  options.has_header = false;
  options.delimiter = ' ';
  const TextTable table = read_text_table(path, options);
  std::vector<Eigen::Matrix4d> poses;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& r = table.rows[i];
    const std::string where = fmt::format("{}:{}", path, table.lines[i]);
    EGOM2P_CHECK(r.size() == 12, DataError, "{}: a KITTI pose line has 12 numbers (row-major [R | t]), found {}", where,
                 r.size());
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col) pose(row, col) = r[static_cast<size_t>(row * 4 + col)];
    EGOM2P_CHECK(pose.allFinite(), DataError, "{}: pose has a non-finite value", where);
    poses.push_back(pose);
  }
  EGOM2P_CHECK(!poses.empty(), DataError, "{}: no poses", path);
  return poses;
}

PoseStream read_euroc_trajectory(const std::string& path, RepeatedTimes repeated) {
  TextTableOptions options;
  options.has_header = false;  // EuRoC's header line starts with '#', a comment
  options.delimiter = ',';
  options.min_columns = 8;
  const TextTable table = read_text_table(path, options);
  PoseStream poses;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& r = table.rows[i];
    const std::string where = fmt::format("{}:{}", path, table.lines[i]);
    poses.t.push_back(r[0] / 1e9);
    poses.world_from_cam.push_back(pose_from_tq({r[1], r[2], r[3]}, {r[5], r[6], r[7], r[4]}, where));
  }
  EGOM2P_CHECK(!poses.t.empty(), DataError, "{}: no poses", path);
  check_pose_times(poses, path, repeated);
  return poses;
}

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  throw UsageError(fmt::format("trajectory format '{}': expected tum, kitti or euroc", name));
}

}  // namespace egom2p::data
