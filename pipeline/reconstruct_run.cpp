#include "pipeline/reconstruct_run.h"

#include "pipeline/pretrained_model.h"

#include "data/depth_codec.h"
#include "data/reconstruction.h"
#include "data/signal_images.h"
#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/util/geometry.h"
#include "models/egom2p_generator.h"

#include <fmt/format.h>
#include <torch/torch.h>
#include <opencv2/core.hpp>

#include <chrono>
#include <filesystem>
#include <optional>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The modalities a reconstruction composes: the colour video, its depth and the camera's poses.
constexpr const char* kColour = "rgb";
constexpr const char* kDepth = "depth";
constexpr const char* kCamera = "cam";

/// The depth and camera of a clip, predicted from its colour or taken from it.
struct ClipGeometry {
  const Modality* colour_mod = nullptr;
  const Modality* depth_mod = nullptr;
  const Modality* cam_mod = nullptr;
  ClipSignal colour, depth, cam, given_depth;
  double predict_s = 0;  // tokenization + model + detokenization
};

void check_clip(const Clip& clip, const ReconstructRequest& o) {
  EGOM2P_CHECK(clip.meta().intrinsics.has_value(), DataError, "{}: the clip has no intrinsics", o.input);
  EGOM2P_CHECK(clip.has(kColour), DataError, "{}: the clip has no {} to reconstruct from", o.input, kColour);
  EGOM2P_CHECK(!(o.depth == "given" || o.metric == "fit") || clip.has(kDepth), DataError,
               "{}: the clip has no {} (needed by --depth given / --metric fit)", o.input, kDepth);
  EGOM2P_CHECK(o.cam == "predict" || clip.has(kCamera), DataError, "{}: the clip has no {} (--cam given)", o.input,
               kCamera);
}

/// Predicts `predicted` from the clip's colour tokens; loading the model is not timed.
void predict_geometry(const ReconstructRequest& o, const PretrainedModel& pm, c10::Device device,
                      const std::vector<std::string>& predicted, ClipGeometry& g) {
  const auto t0 = Clock::now();
  const int64_t colour_m = pm.modality_index(kColour);
  models::ClipTokens conditions(static_cast<size_t>(pm.num_modalities()));
  conditions[static_cast<size_t>(colour_m)] = pm.encode_clip(colour_m, g.colour);
  models::Generator generator(pm.model);
  for (const std::string& name : predicted) {
    const int64_t m = pm.modality_index(name);
    const bool video = pm.modality(m).kind() == ModalityKind::kVideo;
    models::GenerationOptions gen;
    gen.steps = video ? o.depth_steps : 1;
    gen.cfg = o.cfg;
    const at::Tensor codes = generator.generate({conditions}, m, gen);
    const at::Tensor values = pm.tokenizer(m).decode(codes.to(device)).to(at::kFloat).cpu()[0];
    // All of a prediction is valid: per pixel for depth, per frame for the camera.
    (name == kDepth ? g.depth : g.cam) =
        ClipSignal{values, video ? at::ones({values.size(0), 1, values.size(2), values.size(3)}, at::kBool)
                                 : at::ones({values.size(0)}, at::kBool)};
  }
  g.predict_s = seconds_since(t0);
}

/// `pm` holds the model (and the modalities g points to) while the geometry is used.
ClipGeometry clip_geometry(const ReconstructRequest& o, const Clip& clip, const Config& runtime_config,
                           c10::Device device, std::optional<PretrainedModel>& pm) {
  std::vector<std::string> predicted;
  if (o.depth == "predict") predicted.push_back(kDepth);
  if (o.cam == "predict") predicted.push_back(kCamera);
  ClipGeometry g;
  if (!predicted.empty()) {
    std::vector<std::string> needed = predicted;
    needed.push_back(kColour);
    pm.emplace(load_pretrained(o.checkpoint, device, needed));
  }
  // The modality formats: the model's, or the config's for one the model lacks (given, not predicted).
  const auto modality = [&](const char* name) -> const Modality* {
    for (int64_t m = 0; pm && m < pm->num_modalities(); ++m)
      if (pm->modality(m).name() == name) return &pm->modality(m);
    return &runtime_config.modality(name);
  };
  g.colour_mod = modality(kColour), g.depth_mod = modality(kDepth), g.cam_mod = modality(kCamera);
  g.colour = g.colour_mod->read(clip);  // the condition and the points' colours
  if (pm) predict_geometry(o, *pm, device, predicted, g);
  if (o.cam == "given") g.cam = g.cam_mod->read(clip);
  if (o.depth == "given" || o.metric == "fit") g.given_depth = g.depth_mod->read(clip);
  if (o.depth == "given") g.depth = g.given_depth;
  return g;
}

/// Metric depth per pixel [frames, 1, H, W] (0 where invalid): the clip's normalization, or one
/// scale and shift fitted in disparity to the clip's depth.
at::Tensor metric_depth(const ReconstructRequest& o, const Clip& clip, const ClipGeometry& g) {
  auto inverse = [](const at::Tensor& normalized, double lo, double hi) {
    return (normalized + 1) * 0.5 * (hi - lo) + lo;
  };
  const std::string& name = g.depth_mod->name();
  at::Tensor inv;
  if (o.depth == "given" || o.metric == "clip") {
    EGOM2P_CHECK(clip.meta().params.count(name), DataError,
                 "{}: the clip has no depth normalization; use --metric fit with a depth", o.input);
    inv = inverse(g.depth.values.to(at::kDouble), clip.meta().param(name, "inv_min", o.input),
                  clip.meta().param(name, "inv_max", o.input));
  } else {
    const ClipSignal& given = g.given_depth;
    const at::Tensor gt_inv =
        inverse(given.values.to(at::kDouble), given.range[0].item<double>(), given.range[1].item<double>());
    const at::Tensor gt_valid = given.valid.to(at::kBool).logical_and(gt_inv.gt(0));
    const auto fit = data::fit_disparity_scale_shift(
        g.depth.values, at::where(gt_valid, gt_inv, at::ones_like(gt_inv)).reciprocal(), gt_valid);
    inv = g.depth.values.to(at::kDouble) * fit.scale + fit.shift;
  }
  const at::Tensor valid = g.depth.valid.to(at::kBool).expand_as(g.depth.values);
  return at::where(valid.logical_and(inv.gt(1e-3)), inv.clamp_min(1e-3).reciprocal(), at::zeros_like(inv))
      .to(at::kFloat);
}

/// Each frame's points, placed by the camera pose of its instant, as frame_NN.ply; returns them all.
std::vector<data::ColouredPoint> write_frame_clouds(const ReconstructRequest& o, const Clip& clip,
                                                    const ClipGeometry& g, const at::Tensor& metres) {
  const SignalShape ds = g.depth_mod->signal(), cs = g.cam_mod->signal();
  const at::Tensor cam_values = g.cam.values.to(at::kDouble).contiguous();
  std::vector<data::ColouredPoint> fused;
  for (int64_t i = 0; i < ds.num_frames; ++i) {
    const double t = static_cast<double>(i) / ds.fps;
    const int64_t k = data::frame_at(t, cs.fps, cam_values.size(0));
    const Eigen::Matrix4d pose = geometry::pose_from_9d(geometry::Vector9d(cam_values[k].data_ptr<double>()));
    const at::Tensor d = metres[i][0].contiguous();
    const cv::Mat depth_m(static_cast<int>(d.size(0)), static_cast<int>(d.size(1)), CV_32FC1, d.data_ptr<float>());
    cv::Mat colour =
        data::rgb_image(g.colour.values[data::frame_at(t, g.colour_mod->signal().fps, g.colour.values.size(0))]);
    if (colour.size() != depth_m.size()) colour = cv::Mat();
    const auto points = data::backproject(depth_m, colour, *clip.meta().intrinsics, pose, o.stride);
    data::write_ply((fs::path(o.out) / fmt::format("frame_{:02d}.ply", i)).string(), points);
    fused.insert(fused.end(), points.begin(), points.end());
  }
  return fused;
}

}  // namespace

ReconstructResult reconstruct_clip(const ReconstructRequest& o, const Config& runtime_config, c10::Device device) {
  EGOM2P_CHECK(!o.checkpoint.empty() || (o.depth == "given" && o.cam == "given"), UsageError,
               "reconstruct: --checkpoint is needed to predict depth or cam (or pass --depth given --cam given)");
  const Clip clip = Clip::open(o.input);
  check_clip(clip, o);
  torch::NoGradGuard no_grad;
  std::optional<PretrainedModel> pm;
  const ClipGeometry g = clip_geometry(o, clip, runtime_config, device, pm);
  const auto t1 = Clock::now();
  const at::Tensor metres = metric_depth(o, clip, g);
  fs::create_directories(o.out);
  const std::vector<data::ColouredPoint> fused = write_frame_clouds(o, clip, g, metres);
  data::write_ply((fs::path(o.out) / "fused.ply").string(), fused);
  ReconstructResult r;
  r.frames = g.depth_mod->signal().num_frames;
  r.points = static_cast<int64_t>(fused.size());
  r.predict_s = g.predict_s;
  r.points_s = seconds_since(t1);
  return r;
}

}  // namespace egom2p::pipeline
