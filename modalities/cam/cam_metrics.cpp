#include "modalities/cam/cam_metrics.h"

#include "framework/runtime/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace egom2p::cam {

Alignment parse_alignment(const std::string& name) {
  if (name == "sim3") return Alignment::kSim3;
  if (name == "se3") return Alignment::kSE3;
  if (name == "none") return Alignment::kNone;
  throw UsageError(fmt::format("unknown alignment '{}' (expected sim3, se3 or none)", name));
}

std::string to_string(Alignment a) { return a == Alignment::kSim3 ? "sim3" : a == Alignment::kSE3 ? "se3" : "none"; }

ErrorStats error_stats(const std::vector<double>& e) {
  ErrorStats s;
  s.count = static_cast<int64_t>(e.size());
  if (e.empty()) return s;
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(e.size());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median =
      sorted.size() % 2 ? sorted[sorted.size() / 2] : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
  s.mean = std::accumulate(e.begin(), e.end(), 0.0) / n;
  for (double x : e) {
    s.sse += x * x;
    s.std += (x - s.mean) * (x - s.mean);
  }
  s.rmse = std::sqrt(s.sse / n);
  s.std = std::sqrt(s.std / n);  // population std, as numpy's (evo)
  return s;
}

namespace {
// atan2(sin, cos) rather than acos(cos): exact for the tiny angles good estimates have.
double rotation_angle_deg(const Eigen::Matrix3d& r) {
  const double c = (r.trace() - 1) / 2;
  const double s = 0.5 * Eigen::Vector3d(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1)).norm();
  return std::atan2(s, c) * 180.0 / M_PI;
}
}  // namespace

TrajectoryErrors trajectory_errors(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est,
                                   Alignment alignment, int64_t delta, bool all_pairs) {
  EGOM2P_CHECK(gt.size() == est.size(), DataError, "camera metrics: {} ground-truth poses vs {} estimated", gt.size(),
               est.size());
  EGOM2P_CHECK(gt.size() >= 2, DataError, "camera metrics need at least 2 poses, got {}", gt.size());
  EGOM2P_CHECK(delta >= 1, UsageError, "camera metrics: delta must be >= 1");
  const size_t n = gt.size();
  TrajectoryErrors out;
  if (alignment != Alignment::kNone) {
    Eigen::Matrix3Xd src(3, n), dst(3, n);
    for (size_t i = 0; i < n; ++i) {
      src.col(static_cast<Eigen::Index>(i)) = est[i].topRightCorner<3, 1>();
      dst.col(static_cast<Eigen::Index>(i)) = gt[i].topRightCorner<3, 1>();
    }
    out.alignment = geometry::umeyama_alignment(src, dst, alignment == Alignment::kSim3);
  }
  const geometry::Sim3& a = out.alignment;
  std::vector<Eigen::Matrix4d> aligned(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
    p.topLeftCorner<3, 3>() = a.rotation * est[i].topLeftCorner<3, 3>();
    p.topRightCorner<3, 1>() = a.apply(est[i].topRightCorner<3, 1>());
    aligned[i] = p;
    out.ate_m.push_back((p.topRightCorner<3, 1>() - gt[i].topRightCorner<3, 1>()).norm());
  }
  // evo's pairs: consecutive ones (0, d), (d, 2d), ...; with all_pairs every (i, i + d).
  const size_t step = all_pairs ? 1 : static_cast<size_t>(delta);
  for (size_t i = 0; i + static_cast<size_t>(delta) < n; i += step) {
    const size_t j = i + static_cast<size_t>(delta);
    const Eigen::Matrix4d q = geometry::invert_rigid(gt[i]) * gt[j];
    const Eigen::Matrix4d p = geometry::invert_rigid(aligned[i]) * aligned[j];
    const Eigen::Matrix4d e = geometry::invert_rigid(q) * p;
    out.rte_m.push_back(e.topRightCorner<3, 1>().norm());
    out.rre_deg.push_back(rotation_angle_deg(e.topLeftCorner<3, 3>()));
  }
  out.ate = error_stats(out.ate_m);
  out.rte = error_stats(out.rte_m);
  out.rre = error_stats(out.rre_deg);
  return out;
}

double ate(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a) {
  return trajectory_errors(gt, est, a).ate.rmse;
}
double rte(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a) {
  return trajectory_errors(gt, est, a).rte.rmse;
}
double rre_deg(const std::vector<Eigen::Matrix4d>& gt, const std::vector<Eigen::Matrix4d>& est, Alignment a) {
  return trajectory_errors(gt, est, a).rre.rmse;
}

std::vector<std::pair<size_t, size_t>> associate(const std::vector<double>& gt_t, const std::vector<double>& est_t,
                                                 double max_dt) {
  std::vector<std::pair<size_t, size_t>> pairs;
  if (gt_t.empty() || est_t.empty()) return pairs;
  const bool est_longer = est_t.size() > gt_t.size();  // evo iterates over the shorter
  const std::vector<double>& shorter = est_longer ? gt_t : est_t;
  const std::vector<double>& longer = est_longer ? est_t : gt_t;
  for (size_t s = 0; s < shorter.size(); ++s) {
    const size_t l = nearest_sample(longer, shorter[s]);
    if (std::abs(longer[l] - shorter[s]) > max_dt) continue;
    pairs.emplace_back(est_longer ? s : l, est_longer ? l : s);
  }
  return pairs;
}

TrajectoryComparison compare_trajectories(const PoseStream& ground_truth, const PoseStream& estimate,
                                          Alignment alignment, double max_dt, int64_t delta, bool all_pairs,
                                          const std::string& gt_name, const std::string& est_name) {
  const auto pairs = associate(ground_truth.t, estimate.t, max_dt);
  EGOM2P_CHECK(pairs.size() >= 3, DataError,
               "{} and {}: only {} poses match within --max-dt {} s (timestamps in the same clock and unit?)", gt_name,
               est_name, pairs.size(), max_dt);
  std::vector<Eigen::Matrix4d> g, e;
  for (const auto& [gi, ei] : pairs) {
    g.push_back(ground_truth.world_from_cam[gi]);
    e.push_back(estimate.world_from_cam[ei]);
  }
  return {pairs.size(), estimate.t.size(), trajectory_errors(g, e, alignment, delta, all_pairs)};
}

TrajectoryComparison compare_paired_trajectories(const std::vector<Eigen::Matrix4d>& ground_truth,
                                                 const std::vector<Eigen::Matrix4d>& estimate, Alignment alignment,
                                                 int64_t delta, bool all_pairs, const std::string& gt_name,
                                                 const std::string& est_name) {
  EGOM2P_CHECK(ground_truth.size() == estimate.size(), DataError,
               "{} has {} poses and {} has {}: poses paired by line need files of equal length", gt_name,
               ground_truth.size(), est_name, estimate.size());
  EGOM2P_CHECK(ground_truth.size() >= 3, DataError, "{} and {}: {} poses, at least 3 needed", gt_name, est_name,
               ground_truth.size());
  return {ground_truth.size(), estimate.size(), trajectory_errors(ground_truth, estimate, alignment, delta, all_pairs)};
}

TrajectoryComparison compare_trajectory_files(const TrajectoryFileRequest& r) {
  using data::TrajectoryFormat;
  if (r.format == TrajectoryFormat::kKitti)
    return compare_paired_trajectories(data::read_kitti_poses(r.gt), data::read_kitti_poses(r.est), r.alignment,
                                       r.delta, r.all_pairs, r.gt, r.est);
  constexpr auto keep = data::RepeatedTimes::kKeep;  // as evo: a repeated time is still a pose
  const PoseStream gt = r.format == TrajectoryFormat::kEuroc ? data::read_euroc_trajectory(r.gt, keep)
                                                             : data::read_tum_trajectory(r.gt, {}, keep);
  const PoseStream est = data::read_tum_trajectory(r.est, {}, keep);
  return compare_trajectories(gt, est, r.alignment, r.max_dt, r.delta, r.all_pairs, r.gt, r.est);
}

}  // namespace egom2p::cam
