#include "data/footage.h"
#include "data/signal_images.h"
#include "data/standardize.h"
#include "data/video_curator.h"
#include "data/video_io.h"
#include "framework/clips/clip_store.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "modalities/rgb/feature_metrics.h"
#include "modalities/rgb/rgb_metrics.h"
#include "models/modality_bases.h"

#include <ATen/ATen.h>

namespace egom2p::rgb {
namespace {

// The rgb frames of a clip window, nearest its frame times, written as the modality's file.
class RgbCurator final : public data::VideoCurator {
 public:
  RgbCurator(const Modality& modality, const FrameStream& stream, const VideoFormat& format, double max_error_s)
      : VideoCurator(modality.name(), stream, data::PixelLayout::kRgb8, format, max_error_s, /*nearest=*/false),
        modality_(modality) {}
  void write_clip(double start, const StreamCurator*, ClipWriter& clip) override {
    modality_.write(clip, {data::rgb_tensor(clip_frames(start)), at::ones({format().num_frames}, at::kBool)});
  }

 private:
  const Modality& modality_;
};

// The rgb modality: colour frames of the head-mounted camera, rgb.mp4 (H.264), [-1, 1].
class RgbModality final : public models::VideoModalityBase {
 public:
  RgbModality() : VideoModalityBase(/*channels=*/3) { set_profile(Profile::kTiny); }
  std::string name() const override { return "rgb"; }

  void visit_config(ConfigVisitor& v) override {
    VideoModalityBase::visit_config(v);
    v.key("crf", encode_.crf, "H.264 quality of rgb.mp4 (0 lossless .. 51; 10 visually lossless)").in_range(0, 51);
    v.key("preset", encode_.preset, "x264 speed/size preset of rgb.mp4")
        .one_of({"ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow"});
  }

  /// A video file or frame list `rgb` of the recording.
  std::unique_ptr<StreamCurator> curator(const CurationContext& c) const override {
    const FrameStream* stream = c.recording.find<FrameStream>(name(), "the rgb modality");
    if (!stream) return nullptr;
    return std::make_unique<RgbCurator>(*this, *stream, format_, c.max_frame_error_s);
  }

  /// PSNR and SSIM per frame, averaged over frames and clips.
  std::map<std::string, double> metrics(const ClipSignal& pred, const ClipSignal& gt) const override {
    EGOM2P_CHECK(pred.values.sizes() == gt.values.sizes() && gt.values.dim() == 5, DataError,
                 "rgb metrics: expected [N, {}, 3, {}, {}] prediction and ground truth", format_.num_frames,
                 format_.height, format_.width);
    double psnr = 0, ssim = 0;
    const int64_t n = gt.values.size(0);
    for (int64_t i = 0; i < n; ++i) {
      const VideoErrors e = video_errors(pred.values[i], gt.values[i]);
      psnr += e.psnr;
      ssim += e.ssim;
    }
    return {{"psnr", psnr / static_cast<double>(n)}, {"ssim", ssim / static_cast<double>(n)}};
  }

  /// fvd: an I3D-like network [B, T, 3, H, W] in [-1, 1] -> [B, F] features; lpips: two
  /// [B, 3, H, W] in [-1, 1] -> [B] distances.
  std::vector<std::string> metric_networks() const override { return {"fvd", "lpips"}; }

  /// FVD over the clips (N >= 2) and LPIPS over every frame, for the networks given.
  std::map<std::string, double> network_metrics(const ClipSignal& pred, const ClipSignal& gt,
                                                const MetricNetworks& networks) const override {
    std::map<std::string, double> out;
    if (auto it = networks.find("fvd"); it != networks.end() && gt.values.size(0) >= 2)
      out["fvd"] = fvd(network(it->second, "FVD network"), pred.values, gt.values);
    if (auto it = networks.find("lpips"); it != networks.end())
      out["lpips"] = lpips(network(it->second, "LPIPS network"), pred.values, gt.values);
    return out;
  }

  /// rgb.mp4 (H.264 at the clip's rate).
  std::vector<std::string> export_files(const ClipSignal& signal, const std::string& dir) const override {
    std::vector<cv::Mat> frames;
    for (int64_t i = 0; i < signal.values.size(0); ++i) frames.push_back(data::rgb_image(signal.values[i]));
    data::VideoEncodeOptions o;
    o.fps = format_.fps;
    o.full_chroma = false;  // yuv420p: plays in browsers and every player
    const std::string path = dir + "/rgb.mp4";
    data::write_video(path, frames, o);
    return {path};
  }

  bool render(const ClipSignal& signal, double t, cv::Mat& canvas) const override {
    canvas = data::rgb_image(signal.values[data::frame_at(t, format_.fps, signal.values.size(0))]);
    return true;
  }

  /// The mean frame: every frame is the clip's mean frame.
  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& gt) const override {
    return {{"mean frame", {gt.values.mean(1, true).expand(gt.values.sizes()).contiguous(), gt.valid}}};
  }

  ClipSignal read_footage(const std::string& path, const FootageOptions&) const override {
    std::vector<cv::Mat> frames =
        data::pick_evenly(data::read_footage(path, data::PixelLayout::kRgb8), format_.num_frames);
    const auto plan = data::CropResize::plan(frames[0].cols, frames[0].rows, format_.width, format_.height);
    for (cv::Mat& f : frames) f = plan.apply(f, /*nearest=*/false);
    return {data::rgb_tensor(frames), at::ones({format_.num_frames}, at::kBool)};
  }

  ClipSignal read(const Clip& clip) const override {
    const std::string path = clip.file("rgb").string();
    const auto frames = data::read_video(path, data::PixelLayout::kRgb8);
    const int64_t n = format_.num_frames, h = format_.height, w = format_.width;
    EGOM2P_CHECK(static_cast<int64_t>(frames.size()) == n, DataError, "{}: {} frames, expected {}", path, frames.size(),
                 n);
    at::Tensor values = at::empty({n, 3, h, w}, at::kFloat);
    for (int64_t i = 0; i < n; ++i) {
      const cv::Mat& m = frames[static_cast<size_t>(i)].image;
      EGOM2P_CHECK(m.rows == h && m.cols == w, DataError, "{}: frame {} is {}x{}, expected {}x{}", path, i, m.cols,
                   m.rows, w, h);
      const at::Tensor hwc = at::from_blob(m.data, {h, w, 3}, {static_cast<int64_t>(m.step[0]), 3, 1}, at::kByte);
      values[i].copy_(hwc.permute({2, 0, 1}).to(at::kFloat).div_(127.5).sub_(1.0));
    }
    return {values, at::ones({n}, at::kBool)};
  }

  void write(ClipWriter& clip, const ClipSignal& signal) const override {
    const int64_t n = format_.num_frames, h = format_.height, w = format_.width;
    EGOM2P_CHECK(signal.values.defined() && signal.values.sizes() == at::IntArrayRef({n, 3, h, w}), DataError,
                 "{}: rgb: expected values [{}, 3, {}, {}]", clip.final_dir().string(), n, h, w);
    const at::Tensor bytes =
        signal.values.add(1.0).mul(127.5).round().clamp(0, 255).to(at::kByte).permute({0, 2, 3, 1}).contiguous();
    std::vector<cv::Mat> frames;
    for (int64_t i = 0; i < n; ++i)
      frames.push_back(cv::Mat(static_cast<int>(h), static_cast<int>(w), CV_8UC3, bytes[i].data_ptr()).clone());
    data::VideoEncodeOptions options = encode_;
    options.fps = format_.fps;
    data::write_video(clip.add("rgb", "rgb.mp4", n, format_.fps).string(), frames, options);
  }

 private:
  // A network, loaded on its first use (metrics run on one thread).
  const FeatureNetwork& network(const std::string& path, const char* role) const {
    auto& slot = networks_[path];
    if (!slot) slot = std::make_shared<FeatureNetwork>(path, role);
    return *slot;
  }

  data::VideoEncodeOptions encode_;
  mutable std::map<std::string, std::shared_ptr<FeatureNetwork>> networks_;
};

}  // namespace
}  // namespace egom2p::rgb

EGOM2P_REGISTER_MODALITY(egom2p::rgb::RgbModality, "rgb", "RGB video, 16 frames at 8 FPS in [-1, 1]");
