// `egom2p metrics cam --gt GT.txt --est EST.txt`: camera-tracking metrics of two TUM-format
// trajectories (`t tx ty tz qx qy qz qw`), associated by nearest timestamp and printed like
// evo's evo_ape / evo_rpe summaries.
#include "app/cli_common.h"

#include "data/adapters/adapter_util.h"
#include "framework/error.h"
#include "modalities/cam/cam_metrics.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct MetricsCamOptions {
  std::string gt, est;
  std::string align = "sim3";
  double max_dt = 0.01;
  int64_t delta = 1;
};

void print_stats(const std::string& title, const cam::ErrorStats& s) {
  fmt::print("{}\n", title);
  for (const auto& [name, value] : {std::pair{"max", s.max}, {"mean", s.mean}, {"median", s.median}, {"min", s.min},
                                    {"rmse", s.rmse}, {"sse", s.sse}, {"std", s.std}})
    fmt::print("{:>10}  {:.6f}\n", name, value);
  fmt::print("{:>10}  {}\n", "pairs", s.count);
}

void run_metrics_cam(const GlobalOptions& global, const MetricsCamOptions& o) {
  apply_global_options(global);
  const cam::Alignment align = cam::parse_alignment(o.align);
  const PoseStream gt = data::read_tum_trajectory(o.gt, geometry::PoseConvention{});
  const PoseStream est = data::read_tum_trajectory(o.est, geometry::PoseConvention{});
  const auto pairs = cam::associate(gt.t, est.t, o.max_dt);
  EGOM2P_CHECK(pairs.size() >= 3, DataError,
               "{} and {}: only {} poses match within --max-dt {} s (timestamps in the same clock and unit?)", o.gt,
               o.est, pairs.size(), o.max_dt);
  std::vector<Eigen::Matrix4d> g, e;
  for (const auto& [gi, ei] : pairs) {
    g.push_back(gt.world_from_cam[gi]);
    e.push_back(est.world_from_cam[ei]);
  }
  const cam::TrajectoryErrors r = cam::trajectory_errors(g, e, align, o.delta);
  fmt::print("metrics cam: {} of {} estimated poses matched within {} s; alignment {}", pairs.size(), est.t.size(),
             o.max_dt, cam::to_string(align));
  if (align != cam::Alignment::kNone) fmt::print(" (scale {:.6f})", r.alignment.scale);
  fmt::print("\n");
  print_stats("APE w.r.t. translation part (m)", r.ate);
  print_stats(fmt::format("RPE w.r.t. translation part (m), delta {} frame(s)", o.delta), r.rte);
  print_stats(fmt::format("RPE w.r.t. rotation angle (deg), delta {} frame(s)", o.delta), r.rre);
  fmt::print("metrics cam: ATE {:.6f} m  RTE {:.6f} m  RRE {:.6f} deg (RMSE)\n", r.ate.rmse, r.rte.rmse, r.rre.rmse);
}

}  // namespace

void add_cmd_metrics(CLI::App& app, GlobalOptions& global) {
  CLI::App* metrics = app.add_subcommand("metrics", "benchmark metrics on files");
  metrics->require_subcommand(1);
  auto o = std::make_shared<MetricsCamOptions>();
  CLI::App* cam_cmd = metrics->add_subcommand("cam", "ATE / RTE / RRE of an estimated trajectory against ground truth (TUM format)");
  cam_cmd->add_option("--gt", o->gt, "ground-truth trajectory, `t tx ty tz qx qy qz qw`")->required();
  cam_cmd->add_option("--est", o->est, "estimated trajectory, same format")->required();
  cam_cmd->add_option("--align", o->align, "sim3 (scale too), se3, or none")->check(CLI::IsMember({"sim3", "se3", "none"}));
  cam_cmd->add_option("--max-dt", o->max_dt, "largest timestamp difference of an associated pair, s")->check(CLI::PositiveNumber);
  cam_cmd->add_option("--delta", o->delta, "frames between the poses of an RPE pair")->check(CLI::PositiveNumber);
  cam_cmd->callback([&global, o] { run_metrics_cam(global, *o); });
}

}  // namespace egom2p::app
