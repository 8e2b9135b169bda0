// `egom2p reconstruct --checkpoint RUN --input CLIP --out DIR`: 4D reconstruction of a 2 s clip.
// Depth and camera are predicted from the clip's rgb (or taken from the clip: --depth given,
// --cam given); predicted relative depth is made metric by the clip's own normalization or by a
// fit to the clip's depth (--metric clip | fit). Each video frame's points are back-projected
// with the clip's intrinsics, placed by the camera pose of that instant, coloured by the rgb
// frame, and written as PLY, with a fused cloud of all frames.
#include "app/cli_common.h"
#include "pipeline/pretrained_model.h"

#include "data/reconstruction.h"
#include "data/signal_images.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/config.h"
#include "framework/error.h"
#include "framework/geometry.h"
#include "framework/modality.h"
#include "framework/runtime.h"
#include "framework/tokenizer.h"
#include "modalities/depth/depth_metrics.h"
#include "models/egom2p_generator.h"

#include <fmt/format.h>
#include <torch/torch.h>
#include <opencv2/core.hpp>

#include <chrono>
#include <filesystem>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct ReconstructOptions {
  ConfigOptions config;
  std::string checkpoint, input, out;
  std::string depth = "predict", cam = "predict", metric = "clip";
  int stride = 1;
  int64_t depth_steps = 6;
  double cfg = 2.0;
};

void run_reconstruct(const GlobalOptions& global, const ReconstructOptions& o) {
  apply_global_options(global);
  const Config runtime_config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(runtime_config.runtime, runtime_config.seed, "");
  const Clip clip = Clip::open(o.input);
  EGOM2P_CHECK(clip.meta().intrinsics.has_value(), DataError, "{}: the clip has no intrinsics", o.input);
  EGOM2P_CHECK(clip.has("rgb"), DataError, "{}: the clip has no rgb to reconstruct from", o.input);
  const bool need_given_depth = o.depth == "given" || o.metric == "fit";
  EGOM2P_CHECK(!need_given_depth || clip.has("depth"), DataError,
               "{}: the clip has no depth (needed by --depth given / "
               "--metric fit)",
               o.input);
  EGOM2P_CHECK(o.cam == "predict" || clip.has("cam"), DataError, "{}: the clip has no cam (--cam given)", o.input);
  const Config& mods = runtime_config;  // the modality formats, when nothing is predicted
  torch::NoGradGuard no_grad;

  std::optional<PretrainedModel> pm;
  std::vector<std::string> predicted;
  if (o.depth == "predict") predicted.push_back("depth");
  if (o.cam == "predict") predicted.push_back("cam");
  ClipSignal depth, cam;
  const Modality* depth_mod = &mods.modality("depth");
  const Modality* cam_mod = &mods.modality("cam");
  const Modality* rgb_mod = &mods.modality("rgb");
  double t_predict = 0;
  if (!predicted.empty()) {
    std::vector<std::string> needed = predicted;
    needed.push_back("rgb");
    pm.emplace(load_pretrained(o.checkpoint, rc.device, needed));
    depth_mod = &pm->modality(pm->modality_index("depth"));
    cam_mod = &pm->modality(pm->modality_index("cam"));
    rgb_mod = &pm->modality(pm->modality_index("rgb"));
  }
  const ClipSignal rgb = rgb_mod->read(clip);  // the condition and the points' colours
  if (pm) {
    const auto t0 = Clock::now();  // loading the model and tokenizers is not counted
    const int64_t rgb_m = pm->modality_index("rgb");
    models::ClipTokens conditions(static_cast<size_t>(pm->num_modalities()));
    conditions[static_cast<size_t>(rgb_m)] = pm->encode_clip(rgb_m, rgb);
    models::Generator generator(pm->model);
    for (const std::string& name : predicted) {
      const int64_t m = pm->modality_index(name);
      models::GenerationOptions g;
      g.steps = name == "depth" ? o.depth_steps : 1;
      g.cfg = o.cfg;
      const at::Tensor codes = generator.generate({conditions}, m, g);
      const at::Tensor values = pm->tokenizer(m).decode(codes.to(rc.device)).to(at::kFloat).cpu()[0];
      // All of a prediction is valid: per pixel for depth, per frame for the camera.
      (name == "depth" ? depth : cam) =
          ClipSignal{values, name == "depth" ? at::ones({values.size(0), 1, values.size(2), values.size(3)}, at::kBool)
                                             : at::ones({values.size(0)}, at::kBool)};
    }
    t_predict = seconds_since(t0);
  }
  const auto t1 = Clock::now();
  if (o.cam == "given") cam = cam_mod->read(clip);
  ClipSignal given_depth;
  if (need_given_depth) given_depth = depth_mod->read(clip);
  if (o.depth == "given") depth = given_depth;
  const SignalShape ds = depth_mod->signal(), cs = cam_mod->signal();

  // Metric depth per pixel: the clip's normalization, or one scale and shift fitted in disparity.
  auto inverse = [](const at::Tensor& normalized, double lo, double hi) {
    return (normalized + 1) * 0.5 * (hi - lo) + lo;
  };
  at::Tensor inv;
  const at::Tensor valid = depth.valid.to(at::kBool).expand_as(depth.values);
  if (o.depth == "given" || o.metric == "clip") {
    EGOM2P_CHECK(clip.meta().params.count(depth_mod->name()), DataError,
                 "{}: the clip has no depth normalization; use --metric fit with a depth", o.input);
    inv = inverse(depth.values.to(at::kDouble), clip.meta().param(depth_mod->name(), "inv_min", o.input),
                  clip.meta().param(depth_mod->name(), "inv_max", o.input));
  } else {
    const at::Tensor gt_inv = inverse(given_depth.values.to(at::kDouble), given_depth.range[0].item<double>(),
                                      given_depth.range[1].item<double>());
    const at::Tensor gt_valid = given_depth.valid.to(at::kBool).logical_and(gt_inv.gt(0));
    const auto fit = depth::fit_disparity_scale_shift(
        depth.values, at::where(gt_valid, gt_inv, at::ones_like(gt_inv)).reciprocal(), gt_valid);
    inv = depth.values.to(at::kDouble) * fit.scale + fit.shift;
  }
  const at::Tensor metres =
      at::where(valid.logical_and(inv.gt(1e-3)), inv.clamp_min(1e-3).reciprocal(), at::zeros_like(inv)).to(at::kFloat);

  const at::Tensor cam_values = cam.values.to(at::kDouble).contiguous();
  fs::create_directories(o.out);
  std::vector<data::ColouredPoint> fused;
  for (int64_t i = 0; i < ds.num_frames; ++i) {
    const double t = static_cast<double>(i) / ds.fps;
    const int64_t k = data::frame_at(t, cs.fps, cam_values.size(0));
    const Eigen::Matrix4d pose = geometry::pose_from_9d(geometry::Vector9d(cam_values[k].data_ptr<double>()));
    const at::Tensor d = metres[i][0].contiguous();
    const cv::Mat depth_m(static_cast<int>(d.size(0)), static_cast<int>(d.size(1)), CV_32FC1, d.data_ptr<float>());
    cv::Mat colour = data::rgb_image(rgb.values[data::frame_at(t, rgb_mod->signal().fps, rgb.values.size(0))]);
    if (colour.size() != depth_m.size()) colour = cv::Mat();
    const auto points = data::backproject(depth_m, colour, *clip.meta().intrinsics, pose, o.stride);
    data::write_ply((fs::path(o.out) / fmt::format("frame_{:02d}.ply", i)).string(), points);
    fused.insert(fused.end(), points.begin(), points.end());
  }
  data::write_ply((fs::path(o.out) / "fused.ply").string(), fused);
  const double t_points = seconds_since(t1);
  fmt::print("reconstruct: {} ({} depth, {} camera, metric by {}): {} frames, {} points fused\n", o.input, o.depth,
             o.cam, o.depth == "given" ? "the clip" : o.metric, ds.num_frames, fused.size());
  fmt::print(
      "reconstruct: prediction {:.3f} s (rgb tokenization + model + detokenization), points {:.3f} s: {:.3f} s "
      "for the 2 s clip\n",
      t_predict, t_points, t_predict + t_points);
  fmt::print("reconstruct: PLY files in {} (fused.ply, frame_NN.ply)\n", o.out);
}

}  // namespace

void add_cmd_reconstruct(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<ReconstructOptions>();
  CLI::App* cmd =
      app.add_subcommand("reconstruct", "4D reconstruction of a clip: per-frame and fused coloured point clouds (PLY)");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--checkpoint", o->checkpoint, "pretraining run folder (needed unless depth and cam are given)");
  cmd->add_option("--input", o->input, "a clip folder (with rgb and intrinsics)")->required();
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--depth", o->depth, "predict (from rgb) or given (the clip's)")
      ->check(CLI::IsMember({"predict", "given"}));
  cmd->add_option("--cam", o->cam, "predict (from rgb) or given (the clip's)")
      ->check(CLI::IsMember({"predict", "given"}));
  cmd->add_option("--metric", o->metric,
                  "predicted depth made metric by the clip's normalization or a fit to its depth")
      ->check(CLI::IsMember({"clip", "fit"}));
  cmd->add_option("--stride", o->stride, "every n-th pixel in each direction")->check(positive_number());
  cmd->add_option("--depth-steps", o->depth_steps, "decoding steps of the depth prediction")->check(positive_number());
  cmd->add_option("--cfg", o->cfg, "classifier-free guidance w of the predictions");
  cmd->callback([&global, o] {
    EGOM2P_CHECK(!o->checkpoint.empty() || (o->depth == "given" && o->cam == "given"), UsageError,
                 "reconstruct: --checkpoint is needed to predict depth or cam (or pass --depth given --cam given)");
    run_reconstruct(global, *o);
  });
}

}  // namespace egom2p::app
