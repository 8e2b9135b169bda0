#pragma once
// Camera-tracking metrics (design.md §11, evo's formulas): ATE after Umeyama Sim(3) / SE(3) / no
// alignment of the estimated positions to ground truth, and RTE / RRE over pose pairs (i, i +
// delta) of E = (Q_i^-1 Q_i+d)^-1 (P_i^-1 P_i+d) with P the aligned estimate: |t_E| and the
// rotation angle of R_E in degrees. Public free functions for tests, `egom2p metrics` and eval.

#include "data/trajectory_files.h"
#include "framework/modality/recording.h"
#include "framework/util/geometry.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::cam {

enum class Alignment { kSim3, kSE3, kNone };
/// "sim3" | "se3" | "none"; UsageError otherwise.
Alignment parse_alignment(const std::string& name);
std::string to_string(Alignment a);

/// Summary statistics of per-pose (or per-pair) errors, as evo prints them.
struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
  int64_t count = 0;
};
ErrorStats error_stats(const std::vector<double>& errors);

struct TrajectoryErrors {
  geometry::Sim3 alignment;     // estimate -> ground truth
  std::vector<double> ate_m;    // per pose
  std::vector<double> rte_m;    // per pair
  std::vector<double> rre_deg;  // per pair
  ErrorStats ate, rte, rre;
};

/// Errors of `estimate` against `ground_truth` (world_from_cam, same length, already
/// associated). RPE pairs as evo's: consecutive (0, d), (d, 2d), ... or, `all_pairs`, every
/// (i, i + d) (evo's --all_pairs). DataError for fewer than 2 poses (3 with alignment) or a
/// degenerate alignment.
TrajectoryErrors trajectory_errors(const std::vector<Eigen::Matrix4d>& ground_truth,
                                   const std::vector<Eigen::Matrix4d>& estimate, Alignment alignment, int64_t delta = 1,
                                   bool all_pairs = false);

/// RMSE conveniences.
double ate(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a);
double rte(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a);
double rre_deg(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a);

/// Pairs (gt index, est index) as evo's associate_trajectories makes them: each pose of the
/// shorter trajectory (the estimate when both are as long) takes the nearest pose of the other,
/// the earlier of two equally near, when within max_dt; two poses may share one. In the shorter
/// one's order; times sorted.
std::vector<std::pair<size_t, size_t>> associate(const std::vector<double>& gt_t, const std::vector<double>& est_t,
                                                 double max_dt);

/// An estimated trajectory against ground truth, as `egom2p metrics cam` prints it.
struct TrajectoryComparison {
  size_t matched = 0;    // pose pairs associated within max_dt (or paired by index)
  size_t estimated = 0;  // poses of the estimate
  TrajectoryErrors errors;
};

/// Associates `estimate` with `ground_truth` by timestamp (associate) and measures the pairs.
/// DataError naming both sources when fewer than 3 poses match.
TrajectoryComparison compare_trajectories(const PoseStream& ground_truth, const PoseStream& estimate,
                                          Alignment alignment, double max_dt, int64_t delta, bool all_pairs,
                                          const std::string& gt_name, const std::string& est_name);

/// Two trajectories of equal length paired by index (KITTI files have no time). DataError naming
/// both sources when the lengths differ or fewer than 3 poses are given.
TrajectoryComparison compare_paired_trajectories(const std::vector<Eigen::Matrix4d>& ground_truth,
                                                 const std::vector<Eigen::Matrix4d>& estimate, Alignment alignment,
                                                 int64_t delta, bool all_pairs, const std::string& gt_name,
                                                 const std::string& est_name);

/// `egom2p metrics cam`: two trajectory files read as `format` says (data/trajectory_files.h),
/// associated (tum, euroc) or paired by line (kitti), and measured.
struct TrajectoryFileRequest {
  std::string gt, est;
  data::TrajectoryFormat format = data::TrajectoryFormat::kTum;
  Alignment alignment = Alignment::kSim3;
  double max_dt = 0.01;
  int64_t delta = 1;
  bool all_pairs = false;
};
TrajectoryComparison compare_trajectory_files(const TrajectoryFileRequest& request);

}  // namespace egom2p::cam
