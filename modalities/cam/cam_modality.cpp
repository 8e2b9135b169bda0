#include "data/clip_streams.h"
#include "data/report_plots.h"
#include "data/signal_images.h"
#include "data/standardize.h"
#include "framework/clips/clip_store.h"
#include "framework/clips/stream_csv.h"
#include "framework/io/atomic_write.h"
#include "framework/io/npy_file.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/stream_curator.h"
#include "framework/runtime/error.h"
#include "framework/util/geometry.h"
#include "modalities/cam/cam_metrics.h"
#include "modalities/cam/cam_motion_coding.h"
#include "models/modality_bases.h"

#include <ATen/ATen.h>
#include <fmt/format.h>
#include <Eigen/Geometry>

namespace egom2p::cam {
namespace {

// A clip window of a recorded trajectory: interpolated (slerp) at the clip's times, relative to
// its first pose, as 9-D vectors. A hole longer than max_gap_s leaves cam out of the clip.
class CamCurator final : public StreamCurator {
 public:
  CamCurator(const models::SequenceModalityBase& modality, const PoseStream& stream, double max_gap_s,
             std::string where)
      : modality_(modality), stream_(stream), max_gap_s_(max_gap_s), where_(std::move(where)) {}
  std::vector<double> times() const override { return stream_.t; }
  void write_clip(double start, const StreamCurator*, ClipWriter& clip) override {
    std::vector<Eigen::Matrix4d> poses;
    try {
      poses =
          geometry::relative_to_first(data::resample_poses(stream_, modality_.clip_times(start), max_gap_s_, where_));
    } catch (const DataError& e) {
      throw WindowUnusable(e.what());
    }
    at::Tensor values = at::empty({static_cast<int64_t>(poses.size()), 9}, at::kFloat);
    for (size_t k = 0; k < poses.size(); ++k) {
      const geometry::Vector9d nine = geometry::pose_to_9d(poses[k]);
      for (int c = 0; c < 9; ++c) values[static_cast<int64_t>(k)][c] = static_cast<float>(nine[c]);
    }
    modality_.write(clip, {values, at::ones({values.size(0)}, at::kBool)});
  }

 private:
  const models::SequenceModalityBase& modality_;
  const PoseStream& stream_;
  double max_gap_s_;
  std::string where_;
};

// The cam modality: camera-to-world poses relative to the first frame, OpenCV axes.
// cam.csv stores row-major [R | t]; the signal is the tokenizer's 9-D vector (6D rotation + t).
class CamModality final : public models::SequenceModalityBase {
 public:
  CamModality() : SequenceModalityBase(/*channels=*/9) { set_profile(Profile::kTiny); }
  std::string name() const override { return "cam"; }

  /// A pose stream `cam` of the recording (OpenCV world-from-camera).
  std::unique_ptr<StreamCurator> curator(const CurationContext& c) const override {
    const PoseStream* stream = c.recording.find<PoseStream>(name(), "the cam modality");
    if (!stream) return nullptr;
    return std::make_unique<CamCurator>(*this, *stream, max_gap_s_, c.recording.path);
  }

  void visit_config(ConfigVisitor& v) override {
    SequenceModalityBase::visit_config(v);
    v.key("token_coding", token_coding_,
          "what a cam token codes: pose (the paper's: the pose relative to the clip's first frame) | motion "
          "(the pose relative to the frame before, so that tokens drawn apart still make one continuous "
          "trajectory); a tokenizer property, so it needs the tokenizer trained with it")
        .one_of({"pose", "motion"});
  }

  /// An array file of the official tools: .npy [frames, 4, 4] world-from-camera poses (made
  /// relative to the first, as the official tokenizer's input) or [frames, 9] poses already in
  /// that 9-D layout.
  ClipSignal read_footage(const std::string& path, const FootageOptions&) const override {
    EGOM2P_CHECK(path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0, UsageError,
                 "{}: cam footage is an .npy of [{}, 4, 4] poses or [{}, 9] 9-D poses", path, format_.num_frames,
                 format_.num_frames);
    const at::Tensor a = read_npy(path).to(at::kDouble);
    const int64_t n = format_.num_frames;
    const bool mats = a.dim() == 3 && a.size(0) == n && a.size(1) == 4 && a.size(2) == 4;
    EGOM2P_CHECK(mats || (a.dim() == 2 && a.size(0) == n && a.size(1) == 9), DataError,
                 "{}: poses of shape [{}], expected [{}, 4, 4] or [{}, 9]", path, fmt::join(a.sizes(), ", "), n, n);
    EGOM2P_CHECK(at::isfinite(a).all().item<bool>(), DataError, "{}: the poses hold NaN or infinite values", path);
    if (!mats) return {a.to(at::kFloat), at::ones({n}, at::kBool)};
    const auto m = a.accessor<double, 3>();
    auto pose = [&](int64_t i) {
      Eigen::Matrix4d p;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) p(r, c) = m[i][r][c];
      return p;
    };
    const Eigen::Matrix4d first = pose(0);
    EGOM2P_CHECK(std::abs(first.topLeftCorner<3, 3>().determinant() - 1.0) < 1e-3, DataError,
                 "{}: the first pose's rotation is not one (determinant {})", path,
                 first.topLeftCorner<3, 3>().determinant());
    const Eigen::Matrix4d inv = first.inverse();
    at::Tensor values = at::empty({n, 9}, at::kFloat);
    auto v = values.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i) {
      const geometry::Vector9d nine = geometry::pose_to_9d(inv * pose(i));
      for (int c = 0; c < 9; ++c) v[i][c] = static_cast<float>(nine[c]);
    }
    return {values, at::ones({n}, at::kBool)};
  }

  ClipSignal read(const Clip& clip) const override {
    const auto path = clip.file("cam");
    const StreamTable table =
        read_stream_csv(path, data::cam_csv_columns(), false, static_cast<size_t>(format_.num_frames));
    const auto poses = data::cam_poses(table, path.string());
    at::Tensor values = at::empty({format_.num_frames, 9}, at::kFloat);
    auto v = values.accessor<float, 2>();
    for (int64_t i = 0; i < format_.num_frames; ++i) {
      const geometry::Vector9d nine = geometry::pose_to_9d(poses[static_cast<size_t>(i)]);
      for (int c = 0; c < 9; ++c) v[i][c] = static_cast<float>(nine[c]);
    }
    return {values, at::ones({format_.num_frames}, at::kBool)};
  }

  /// ATE / RTE / RRE per clip, averaged over clips: Sim(3)-aligned (design.md §11) over the clips
  /// where the alignment is defined, and, with the suffix `_unaligned`, as estimated over all
  /// (how the static baseline is judged, and the model beside it). `sim3_degenerate`: the fraction
  /// of clips whose estimate is (nearly) static, so that Sim(3) is undefined and they have no
  /// aligned errors.
  std::map<std::string, double> metrics(const ClipSignal& pred, const ClipSignal& gt) const override {
    EGOM2P_CHECK(pred.values.sizes() == gt.values.sizes() && pred.values.dim() == 3, DataError,
                 "cam metrics: expected [N, frames, 9] predictions and ground truth");
    const at::Tensor p = pred.values.to(at::kDouble).contiguous(), g = gt.values.to(at::kDouble).contiguous();
    std::map<std::string, double> out, aligned_sum;
    const int64_t n = p.size(0);
    int64_t aligned = 0;
    for (int64_t i = 0; i < n; ++i) {
      std::vector<Eigen::Matrix4d> a, b;
      for (int64_t k = 0; k < p.size(1); ++k) {
        a.push_back(geometry::pose_from_9d(geometry::Vector9d(p[i][k].data_ptr<double>())));
        b.push_back(geometry::pose_from_9d(geometry::Vector9d(g[i][k].data_ptr<double>())));
      }
      const TrajectoryErrors none = trajectory_errors(b, a, Alignment::kNone);
      out["ate_m_unaligned"] += none.ate.rmse;
      out["rte_m_unaligned"] += none.rte.rmse;
      out["rre_deg_unaligned"] += none.rre.rmse;
      try {
        const TrajectoryErrors sim3 = trajectory_errors(b, a, Alignment::kSim3);
        aligned_sum["ate_m"] += sim3.ate.rmse;
        aligned_sum["rte_m"] += sim3.rte.rmse;
        aligned_sum["rre_deg"] += sim3.rre.rmse;
        ++aligned;
      } catch (const DataError&) {  // a (nearly) static estimate: Sim(3) is degenerate
      }
    }
    for (auto& [k, v] : out) v /= static_cast<double>(n);
    for (const auto& [k, v] : aligned_sum) out[k] = v / static_cast<double>(aligned);
    out["sim3_degenerate"] = static_cast<double>(n - aligned) / static_cast<double>(n);
    return out;
  }

  /// cam_tum.txt (`t tx ty tz qx qy qz qw`, for evo and `egom2p metrics cam`) and cam_poses.csv
  /// (t and the row-major 4x4 camera-to-world matrix, OpenCV axes, relative to the first frame).
  std::vector<std::string> export_files(const ClipSignal& signal, const std::string& dir) const override {
    std::string tum = "# egom2p predict: t tx ty tz qx qy qz qw (camera-to-world, OpenCV axes)\n";
    std::string csv = "t,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33\n";
    for (const auto& [t, pose] : poses(signal)) {
      const Eigen::Quaterniond q(pose.topLeftCorner<3, 3>());
      const Eigen::Vector3d p = pose.topRightCorner<3, 1>();
      tum += fmt::format("{:.6f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", t, p.x(), p.y(), p.z(), q.x(),
                         q.y(), q.z(), q.w());
      csv += fmt::format("{:.6f}", t);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) csv += fmt::format(",{:.9f}", pose(r, c));
      csv += "\n";
    }
    write_file_atomic(dir + "/cam_tum.txt", tum);
    write_file_atomic(dir + "/cam_poses.csv", csv);
    return {dir + "/cam_tum.txt", dir + "/cam_poses.csv"};
  }

  /// A top-down inset of the trajectory (x right, z forward) with the pose at time t marked.
  bool render(const ClipSignal& signal, double t, cv::Mat& canvas) const override {
    if (canvas.empty()) return false;
    std::vector<cv::Point2d> path;
    for (const auto& [time, pose] : poses(signal)) path.emplace_back(pose(0, 3), pose(2, 3));
    data::draw_path_inset(canvas, path, data::frame_at(t, format_.fps, static_cast<int64_t>(path.size())));
    return true;
  }

  /// The static camera: the identity pose at every frame.
  /// The trajectory top-down (x right, z forward), ground truth and prediction.
  bool report_plot(const ClipSignal& truth, const ClipSignal& pred, const std::string& task,
                   cv::Mat& image) const override {
    auto column = [](const ClipSignal& s, int64_t c) {
      const at::Tensor v = s.values.select(1, c).to(at::kDouble).contiguous();
      return std::vector<double>(v.data_ptr<double>(), v.data_ptr<double>() + v.numel());
    };
    data::PlotOptions o;
    o.title = "camera trajectory, top-down (" + task + ")";
    o.x_label = "x (m)";
    o.y_label = "z (m)";
    o.equal_axes = true;
    o.markers = true;
    image = data::line_plot({{"ground truth", column(truth, 6), column(truth, 8), data::plot_colour(0)},
                             {"predicted", column(pred, 6), column(pred, 8), data::plot_colour(3)}},
                            o);
    return true;
  }

  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& gt) const override {
    const geometry::Vector9d identity = geometry::pose_to_9d(Eigen::Matrix4d::Identity());
    at::Tensor row = at::empty({9}, at::kFloat);
    for (int c = 0; c < 9; ++c) row[c] = static_cast<float>(identity[c]);
    return {{"static camera", {row.expand(gt.values.sizes()).contiguous(), gt.valid}}};
  }

  void write(ClipWriter& clip, const ClipSignal& signal) const override {
    const int64_t n = format_.num_frames;
    EGOM2P_CHECK(
        signal.values.defined() && signal.values.dim() == 2 && signal.values.size(0) == n && signal.values.size(1) == 9,
        DataError, "{}: cam: expected values [{}, 9]", clip.final_dir().string(), n);
    const at::Tensor values = signal.values.to(at::kFloat).contiguous();
    auto v = values.accessor<float, 2>();
    std::vector<double> t;
    std::vector<Eigen::Matrix4d> poses;
    for (int64_t i = 0; i < n; ++i) {
      geometry::Vector9d nine;
      for (int c = 0; c < 9; ++c) nine[c] = decimal_of_float(v[i][c]);
      t.push_back(static_cast<double>(i) / format_.fps);
      poses.push_back(geometry::pose_from_9d(nine));  // a predicted 6D becomes a true rotation
    }
    write_stream_csv(clip.add("cam", "cam.csv", n, format_.fps), data::cam_table(t, poses));
  }

 protected:
  std::shared_ptr<const models::SignalCoding> tokenizer_coding() const override {
    if (token_coding_ == "pose") return nullptr;
    return std::make_shared<MotionCoding>(format_.fps);
  }

 private:
  std::string token_coding_ = "pose";

  std::vector<std::pair<double, Eigen::Matrix4d>> poses(const ClipSignal& signal) const {
    const at::Tensor v = signal.values.to(at::kDouble).contiguous();
    std::vector<std::pair<double, Eigen::Matrix4d>> out;
    for (int64_t i = 0; i < v.size(0); ++i)
      out.emplace_back(static_cast<double>(i) / format_.fps,
                       geometry::pose_from_9d(geometry::Vector9d(v[i].data_ptr<double>())));
    return out;
  }
};

}  // namespace
}  // namespace egom2p::cam

EGOM2P_REGISTER_MODALITY(egom2p::cam::CamModality, "cam",
                         "camera trajectory, 60 x 9 at 30 FPS: 6D rotation + translation");
