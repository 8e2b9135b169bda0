// `egom2p metrics cam --gt GT --est EST [--format tum|kitti|euroc]`: camera-tracking metrics of
// two trajectory files as evo_ape / evo_rpe take them (TUM pairs associated by nearest
// timestamp, KITTI paired by line, EuRoC ground truth against a TUM estimate), printed like
// their summaries.
// `egom2p metrics depth --gt GT.npy --pred PRED.npy --max-depth M`: video-depth metrics of arrays.
// `egom2p metrics <modality> --gt CLIPS --pred CLIPS` (a plugin's: `metrics clips --modality M`):
// the modality's own metrics (the functions eval uses) on clip folders, e.g. curated ground truth
// against egom2p predict.
#include "app/cli_common.h"

#include "framework/config/config.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "modalities/cam/cam_metrics.h"
#include "modalities/depth/depth_metrics.h"
#include "pipeline/clip_metrics.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::app {
namespace {

struct MetricsCamOptions {
  cam::TrajectoryFileRequest request;
  std::string format = "tum";
  std::string align = "sim3";
};

void print_stats(const std::string& title, const cam::ErrorStats& s) {
  fmt::print("{}\n", title);
  for (const auto& [name, value] : {std::pair{"max", s.max},
                                    {"mean", s.mean},
                                    {"median", s.median},
                                    {"min", s.min},
                                    {"rmse", s.rmse},
                                    {"sse", s.sse},
                                    {"std", s.std}})
    fmt::print("{:>10}  {:.6f}\n", name, value);
  fmt::print("{:>10}  {}\n", "pairs", s.count);
}

void run_metrics_cam(const GlobalOptions& global, MetricsCamOptions o) {
  apply_global_options(global);
  cam::TrajectoryFileRequest& q = o.request;
  q.alignment = cam::parse_alignment(o.align);
  q.format = data::parse_trajectory_format(o.format);
  const cam::TrajectoryComparison c = cam::compare_trajectory_files(q);
  const cam::TrajectoryErrors& r = c.errors;
  if (q.format == data::TrajectoryFormat::kKitti)
    fmt::print("metrics cam: {} poses paired by line; alignment {}", c.matched, cam::to_string(q.alignment));
  else
    fmt::print("metrics cam: {} of {} estimated poses matched within {} s; alignment {}", c.matched, c.estimated,
               q.max_dt, cam::to_string(q.alignment));
  if (q.alignment != cam::Alignment::kNone) fmt::print(" (scale {:.6f})", r.alignment.scale);
  fmt::print("\n");
  print_stats("APE w.r.t. translation part (m)", r.ate);
  const std::string pairs = q.all_pairs ? "all pairs" : "consecutive pairs";
  print_stats(fmt::format("RPE w.r.t. translation part (m), delta {} frame(s), {}", q.delta, pairs), r.rte);
  print_stats(fmt::format("RPE w.r.t. rotation angle (deg), delta {} frame(s), {}", q.delta, pairs), r.rre);
  fmt::print("metrics cam: ATE {:.6f} m  RTE {:.6f} m  RRE {:.6f} deg (RMSE)\n", r.ate.rmse, r.rte.rmse, r.rre.rmse);
}

struct MetricsClipOptions {
  std::string modality;
  std::string gt, pred;
  std::vector<std::string> networks;  // metric=path
  ConfigOptions config;
};

std::string metric_line(const std::map<std::string, double>& metrics) {
  std::string line;
  for (const auto& [k, v] : metrics) line += fmt::format("  {} {:.6g}", k, v);
  return line;
}

void run_metrics_clips(const GlobalOptions& global, const MetricsClipOptions& o) {
  apply_global_options(global);
  const Config config = load_config(o.config.file, o.config.overrides);
  const Modality& modality = config.modality(o.modality);
  const pipeline::ClipMetricsRequest request{o.gt, o.pred, pipeline::parse_metric_networks(modality, o.networks)};
  const pipeline::ClipMetrics m = pipeline::compare_clip_folders(modality, request);
  fmt::print("metrics {}: {} clip(s)\n", o.modality, m.clips.size());
  for (size_t i = 0; i < m.clips.size() && m.clips.size() > 1; ++i)
    fmt::print("  {}:{}\n", m.clips[i], metric_line(m.each[i]));
  fmt::print("metrics {}: mean over clips:{}\n", o.modality, metric_line(m.mean));
}

struct MetricsDepthOptions {
  MetricsClipOptions clips;
  std::string pred_space;
  double max_depth = 0;
};

bool is_array_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".npy" || ext == ".npz";
}

// Arrays (.npy / .npz) as depth benchmarks ship them, or clip folders as the other modalities.
void run_metrics_depth(const GlobalOptions& global, const MetricsDepthOptions& o) {
  const bool arrays = is_array_file(o.clips.gt);
  if (!arrays) {
    EGOM2P_CHECK(o.pred_space.empty() && o.max_depth == 0, UsageError,
                 "metrics depth: --pred-space and --max-depth are for .npy / .npz arrays; clip folders take the "
                 "depth modality's settings (--set modalities.depth...)");
    return run_metrics_clips(global, o.clips);
  }
  EGOM2P_CHECK(is_array_file(o.clips.pred), UsageError, "metrics depth: --gt is an array, so --pred must be one: {}",
               o.clips.pred);
  EGOM2P_CHECK(o.max_depth > 0, UsageError,
               "metrics depth: arrays need --max-depth M, the dataset's depth range in metres (e.g. 10 NYU, 80 KITTI)");
  apply_global_options(global);
  const depth::PredictionSpace space = depth::parse_prediction_space(o.pred_space.empty() ? "disparity" : o.pred_space);
  const depth::DepthErrors e = depth::depth_file_errors(o.clips.gt, o.clips.pred, space, o.max_depth);
  fmt::print("metrics depth: {} frame(s) with valid pixels; disparity scale {:.6g} shift {:.6g}\n", e.frames,
             e.alignment.scale, e.alignment.shift);
  fmt::print("metrics depth: mean over frames:{}\n", metric_line({{"abs_rel", e.abs_rel}, {"delta1", e.delta1}}));
}

}  // namespace

void add_cmd_metrics(CLI::App& app, GlobalOptions& global) {
  CLI::App* metrics = app.add_subcommand("metrics", "benchmark metrics on files");
  metrics->require_subcommand(1);
  auto o = std::make_shared<MetricsCamOptions>();
  CLI::App* cam_cmd =
      metrics->add_subcommand("cam", "ATE / RTE / RRE of an estimated trajectory against ground truth (as evo_ape)");
  cam_cmd->add_option("--gt", o->request.gt, "ground-truth trajectory file")->required();
  cam_cmd->add_option("--est", o->request.est, "estimated trajectory file")->required();
  cam_cmd
      ->add_option("--format", o->format,
                   "tum: both `t tx ty tz qx qy qz qw`; kitti: both 12 numbers a line ([R | t]), paired by line; "
                   "euroc: --gt a EuRoC data.csv (ns, w-first quaternion), --est TUM")
      ->check(CLI::IsMember({"tum", "kitti", "euroc"}));
  cam_cmd->add_option("--align", o->align, "sim3 (scale too), se3, or none")
      ->check(CLI::IsMember({"sim3", "se3", "none"}));
  cam_cmd->add_option("--max-dt", o->request.max_dt, "largest timestamp difference of an associated pair, s")
      ->check(positive_number());
  cam_cmd->add_option("--delta", o->request.delta, "frames between the poses of an RPE pair")->check(positive_number());
  cam_cmd->add_flag("--all-pairs", o->request.all_pairs,
                    "RPE over every pair (i, i + delta), as evo's --all_pairs (default: consecutive pairs)");
  cam_cmd->callback([&global, o] { run_metrics_cam(global, *o); });

  // The clip-folder metrics: one command per built-in modality without one of its own (cam's
  // is the trajectory files'), and `clips --modality M` for any (a plugin's too).
  auto add_clip_command = [&](const std::string& command, const std::string& modality, const std::string& what) {
    auto c = std::make_shared<MetricsClipOptions>();
    c->modality = modality;
    CLI::App* cmd = metrics->add_subcommand(command, what);
    if (modality.empty())
      cmd->add_option("--modality", c->modality, "a registered modality (egom2p modalities)")->required();
    cmd->add_option("--gt", c->gt, "ground-truth clip folder, or a folder of clip folders")->required();
    cmd->add_option("--pred", c->pred, "predicted clip folder(s), matched by clip id")->required();
    cmd->add_option("--network", c->networks, "metric=path: a learned metric's TorchScript network (rgb: fvd, lpips)");
    add_config_options(*cmd, c->config, false);
    cmd->callback([&global, c] { run_metrics_clips(global, *c); });
  };
  auto d = std::make_shared<MetricsDepthOptions>();
  d->clips.modality = "depth";
  CLI::App* depth_cmd = metrics->add_subcommand(
      "depth", "AbsRel / delta<1.25 of depth: .npy / .npz arrays ([T, H, W] metres, 0 = invalid) or clip folders");
  depth_cmd->add_option("--gt", d->clips.gt, "ground truth: an .npy / .npz array, or clip folder(s)")->required();
  depth_cmd->add_option("--pred", d->clips.pred, "prediction: an array of the same shape, or clip folder(s)")
      ->required();
  depth_cmd->add_option("--pred-space", d->pred_space, "arrays: the prediction is a disparity (default) or a depth")
      ->check(CLI::IsMember({"disparity", "depth"}));
  depth_cmd->add_option("--max-depth", d->max_depth, "arrays: the dataset's depth range, m (needed with arrays)")
      ->check(positive_number());
  depth_cmd->add_option("--network", d->clips.networks, "clips: metric=path, a learned metric's network");
  add_config_options(*depth_cmd, d->clips.config, false);
  depth_cmd->callback([&global, d] { run_metrics_depth(global, *d); });

  auto taken = [&](const std::string& name) {
    for (const CLI::App* sub : metrics->get_subcommands([](CLI::App*) { return true; }))
      if (sub->get_name() == name) return true;
    return false;
  };
  for (const std::string& name : ModalityRegistry::global().names())
    if (!taken(name))
      add_clip_command(name, name, ModalityRegistry::global().at(name).help + ": its metrics on clip folders");
  add_clip_command("clips", "", "a modality's metrics on clip folders");
}

}  // namespace egom2p::app
