#include "data/clip_streams.h"
#include "data/report_plots.h"
#include "data/signal_images.h"
#include "data/standardize.h"
#include "framework/io/atomic_write.h"
#include "framework/io/npy_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/stream_curator.h"
#include "framework/runtime/error.h"
#include "modalities/gaze/gaze_metrics.h"
#include "models/modality_bases.h"

#include <ATen/ATen.h>

#include <fmt/format.h>
#include <cmath>

namespace egom2p::gaze {
namespace {

// A clip window of recorded gaze: resampled, then carried into the camera stream's crop; a point
// outside the crop is kept and marked invalid.
class GazeCurator final : public StreamCurator {
 public:
  GazeCurator(const models::SequenceModalityBase& modality, const PointStream& stream, double max_gap_s)
      : modality_(modality), stream_(stream), max_gap_s_(max_gap_s) {}
  std::vector<double> times() const override { return stream_.t; }
  void write_clip(double start, const StreamCurator* camera, ClipWriter& clip) override {
    const PointStream g = data::resample_points(stream_, modality_.clip_times(start), max_gap_s_);
    const auto n = static_cast<int64_t>(g.t.size());
    at::Tensor values = at::empty({n, 2}, at::kFloat);
    at::Tensor valid = at::empty({n}, at::kBool);
    for (int64_t k = 0; k < n; ++k) {
      Eigen::Vector2d p = g.point[static_cast<size_t>(k)];
      bool ok = g.valid[static_cast<size_t>(k)];
      if (camera && p.allFinite()) {
        p = camera->clip_point(p);
        ok = ok && data::inside_image(p);
      }
      values[k][0] = static_cast<float>(p.x());
      values[k][1] = static_cast<float>(p.y());
      valid[k] = ok;
    }
    modality_.write(clip, {values, valid});
  }

 private:
  const models::SequenceModalityBase& modality_;
  const PointStream& stream_;
  double max_gap_s_;
};

// The gaze modality: gaze points x, y in [0, 1] with validity. The stream file is
// the generic one of the base (gaze.csv, t,x,y,valid); invalid rows stay in the clip, marked.
class GazeModality final : public models::SequenceModalityBase {
 public:
  GazeModality() : SequenceModalityBase(/*channels=*/2) {
    set_profile(Profile::kTiny);
    max_gap_s_ = 0.15;  // 10 Hz sources (Aria MPS eye gaze) still interpolate
  }
  std::string name() const override { return "gaze"; }

  /// An image-point stream `gaze` of the recording, normalized to its camera image.
  std::unique_ptr<StreamCurator> curator(const CurationContext& c) const override {
    const PointStream* stream = c.recording.find<PointStream>(name(), "the gaze modality");
    if (!stream) return nullptr;
    return std::make_unique<GazeCurator>(*this, *stream, max_gap_s_);
  }

 protected:
  std::vector<std::string> csv_columns() const override { return data::gaze_csv_columns(); }
  bool csv_has_valid() const override { return true; }
  bool masked_reconstruction() const override { return true; }

 public:
  std::map<std::string, double> metrics(const ClipSignal& pred, const ClipSignal& gt) const override {
    return {{"mse", mse(pred.values, gt.values, gt.valid)},
            {"mse_x", mse_axis(pred.values, gt.values, gt.valid, 0)},
            {"mse_y", mse_axis(pred.values, gt.values, gt.valid, 1)}};
  }

  /// An .npy [frames, 2] of gaze points (the official tools' gaze.npy): in [0, 1], or in pixels of
  /// a source image (options.pixel_*), normalized into its centred crop as the official
  /// tokenizer's reader does; NaN rows, and points beyond [-0.2, 1.2], are invalid.
  ClipSignal read_footage(const std::string& path, const FootageOptions& o) const override {
    EGOM2P_CHECK(path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0, UsageError,
                 "{}: gaze footage is an .npy of [{}, 2] points", path, format_.num_frames);
    at::Tensor g = read_npy(path).to(at::kDouble);
    const int64_t n = format_.num_frames;
    EGOM2P_CHECK(g.dim() == 2 && g.size(0) == n && g.size(1) == 2, DataError,
                 "{}: gaze of shape [{}], expected [{}, 2]", path, fmt::join(g.sizes(), ", "), n);
    EGOM2P_CHECK((o.pixel_width > 0) == (o.pixel_height > 0), UsageError, "{}: give both pixel width and height", path);
    if (o.pixel_width > 0) {
      const double cw = o.crop_width > 0 ? o.crop_width : o.pixel_width,
                   ch = o.crop_height > 0 ? o.crop_height : o.pixel_height;
      const at::Tensor size = at::tensor({o.pixel_width, o.pixel_height}, at::kDouble);
      const at::Tensor crop = at::tensor({cw, ch}, at::kDouble);
      g = (g - (size - crop) / 2) / crop;  // pixels -> the centred crop's [0, 1]
    }
    const at::Tensor valid = at::isfinite(g).all(1) & (g <= 1.2).all(1) & (g >= -0.2).all(1);
    g = at::where(valid.unsqueeze(1), g, at::zeros_like(g));
    return {g.to(at::kFloat), valid};
  }

  /// gaze.csv: t,x,y,valid (x, y in [0, 1], image coordinates).
  std::vector<std::string> export_files(const ClipSignal& signal, const std::string& dir) const override {
    std::string csv = "t,x,y,valid\n";
    const at::Tensor v = signal.values.to(at::kDouble).contiguous();
    for (int64_t i = 0; i < v.size(0); ++i) {
      const bool ok = !signal.valid.defined() || signal.valid[i].item<bool>();
      csv += fmt::format("{:.6f},{:.6f},{:.6f},{}\n", static_cast<double>(i) / format_.fps, v[i][0].item<double>(),
                         v[i][1].item<double>(), ok ? 1 : 0);
    }
    const std::string path = dir + "/gaze.csv";
    write_file_atomic(path, csv);
    return {path};
  }

  /// The gaze point at time t as a dot (nothing where the sample is invalid).
  bool render(const ClipSignal& signal, double t, cv::Mat& canvas) const override {
    const int64_t i = data::frame_at(t, format_.fps, signal.values.size(0));
    if (canvas.empty() || (signal.valid.defined() && !signal.valid[i].item<bool>())) return false;
    data::draw_point(canvas, signal.values[i][0].item<double>(), signal.values[i][1].item<double>(),
                     cv::Scalar(60, 255, 60));
    return true;
  }

  /// x and y over the clip's time, ground truth (invalid samples left out) and prediction.
  bool report_plot(const ClipSignal& truth, const ClipSignal& pred, const std::string& task,
                   cv::Mat& image) const override {
    const int64_t n = truth.values.size(0);
    std::vector<double> t;
    for (int64_t k = 0; k < n; ++k) t.push_back(static_cast<double>(k) / format_.fps);
    auto axis = [&](const ClipSignal& s, int64_t a, bool masked) {
      std::vector<double> out;
      for (int64_t k = 0; k < n; ++k) {
        const bool ok = !masked || !s.valid.defined() || s.valid[k].item<bool>();
        out.push_back(ok ? s.values[k][a].item<double>() : NAN);
      }
      return out;
    };
    data::PlotOptions o;
    o.title = "gaze (" + task + "), normalized image coordinates";
    o.x_label = "time (s)";
    o.y_label = "x, y";
    image = data::line_plot({{"x ground truth", t, axis(truth, 0, true), data::plot_colour(0)},
                             {"x predicted", t, axis(pred, 0, false), data::plot_colour(1)},
                             {"y ground truth", t, axis(truth, 1, true), data::plot_colour(2)},
                             {"y predicted", t, axis(pred, 1, false), data::plot_colour(3)}},
                            o);
    return true;
  }

  /// Centre gaze: (0.5, 0.5) at every frame.
  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& gt) const override {
    return {{"centre gaze", {at::full(gt.values.sizes(), 0.5, at::kFloat), gt.valid}}};
  }
};

}  // namespace
}  // namespace egom2p::gaze

EGOM2P_REGISTER_MODALITY(egom2p::gaze::GazeModality, "gaze",
                         "2D eye gaze, 60 x 2 at 30 FPS, normalized image coordinates");
