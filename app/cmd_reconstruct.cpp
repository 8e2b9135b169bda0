// `egom2p reconstruct --checkpoint RUN --input CLIP --out DIR`: 4D reconstruction of a 2 s clip
// (pipeline/reconstruct_run.h): per-frame and fused coloured point clouds as PLY.
#include "app/cli_common.h"
#include "pipeline/reconstruct_run.h"

#include "framework/config/config.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct ReconstructOptions {
  ConfigOptions config;
  ReconstructRequest request;
};

void run_reconstruct(const GlobalOptions& global, const ReconstructOptions& o) {
  apply_global_options(global);
  const Config runtime_config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(runtime_config.runtime, runtime_config.seed, "");
  const ReconstructRequest& q = o.request;
  const ReconstructResult r = reconstruct_clip(q, runtime_config, rc.device);
  fmt::print("reconstruct: {} ({} depth, {} camera, metric by {}): {} frames, {} points fused\n", q.input, q.depth,
             q.cam, q.depth == "given" ? "the clip" : q.metric, r.frames, r.points);
  fmt::print(
      "reconstruct: prediction {:.3f} s (rgb tokenization + model + detokenization), points {:.3f} s: {:.3f} s "
      "for the 2 s clip\n",
      r.predict_s, r.points_s, r.predict_s + r.points_s);
  fmt::print("reconstruct: PLY files in {} (fused.ply, frame_NN.ply)\n", q.out);
}

}  // namespace

void add_cmd_reconstruct(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<ReconstructOptions>();
  CLI::App* cmd =
      app.add_subcommand("reconstruct", "4D reconstruction of a clip: per-frame and fused coloured point clouds (PLY)");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--checkpoint", o->request.checkpoint,
                  "pretraining run folder (needed unless depth and cam are given)");
  cmd->add_option("--input", o->request.input, "a clip folder (with rgb and intrinsics)")->required();
  cmd->add_option("--out", o->request.out, "output folder")->required();
  cmd->add_option("--depth", o->request.depth, "predict (from rgb) or given (the clip's)")
      ->check(CLI::IsMember({"predict", "given"}));
  cmd->add_option("--cam", o->request.cam, "predict (from rgb) or given (the clip's)")
      ->check(CLI::IsMember({"predict", "given"}));
  cmd->add_option("--metric", o->request.metric,
                  "predicted depth made metric by the clip's normalization or a fit to its depth")
      ->check(CLI::IsMember({"clip", "fit"}));
  cmd->add_option("--stride", o->request.stride, "every n-th pixel in each direction")->check(positive_number());
  cmd->add_option("--depth-steps", o->request.depth_steps, "decoding steps of the depth prediction")
      ->check(positive_number());
  cmd->add_option("--cfg", o->request.cfg, "classifier-free guidance w of the predictions");
  cmd->callback([&global, o] { run_reconstruct(global, *o); });
}

}  // namespace egom2p::app
