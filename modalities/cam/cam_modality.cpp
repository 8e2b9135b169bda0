#include "data/clip_streams.h"
#include "framework/clip_signal.h"
#include "framework/clip_store.h"
#include "framework/error.h"
#include "framework/geometry.h"
#include "framework/modality.h"
#include "framework/stream_csv.h"
#include "models/modality_bases.h"
#include "modalities/cam/cam_metrics.h"

#include <ATen/ATen.h>

namespace egom2p::cam {
namespace {

// The cam modality: camera-to-world poses relative to the first frame, OpenCV axes (DESIGN 4.1).
// cam.csv stores row-major [R | t]; the signal is the tokenizer's 9-D vector (6D rotation + t).
class CamModality final : public models::SequenceModalityBase {
 public:
  CamModality() : SequenceModalityBase(/*channels=*/9) { set_profile(Profile::kTiny); }
  std::string name() const override { return "cam"; }

  ClipSignal read(const Clip& clip) const override {
    const auto path = clip.file("cam");
    const StreamTable table = read_stream_csv(path, data::cam_csv_columns(), false,
                                              static_cast<size_t>(format_.num_frames));
    const auto poses = data::cam_poses(table, path.string());
    at::Tensor values = at::empty({format_.num_frames, 9}, at::kFloat);
    auto v = values.accessor<float, 2>();
    for (int64_t i = 0; i < format_.num_frames; ++i) {
      const geometry::Vector9d nine = geometry::pose_to_9d(poses[static_cast<size_t>(i)]);
      for (int c = 0; c < 9; ++c) v[i][c] = static_cast<float>(nine[c]);
    }
    return {values, at::ones({format_.num_frames}, at::kBool)};
  }

  /// ATE / RTE / RRE per clip, averaged over clips: Sim(3)-aligned (DESIGN 11) and, with the
  /// suffix `_unaligned`, as estimated (how the static baseline is judged, and the model beside it).
  std::map<std::string, double> metrics(const ClipSignal& pred, const ClipSignal& gt) const override {
    EGOM2P_CHECK(pred.values.sizes() == gt.values.sizes() && pred.values.dim() == 3, DataError,
                 "cam metrics: expected [N, frames, 9] predictions and ground truth");
    const at::Tensor p = pred.values.to(at::kDouble).contiguous(), g = gt.values.to(at::kDouble).contiguous();
    std::map<std::string, double> sum;
    const int64_t n = p.size(0);
    for (int64_t i = 0; i < n; ++i) {
      std::vector<Eigen::Matrix4d> a, b;
      for (int64_t k = 0; k < p.size(1); ++k) {
        a.push_back(geometry::pose_from_9d(geometry::Vector9d(p[i][k].data_ptr<double>())));
        b.push_back(geometry::pose_from_9d(geometry::Vector9d(g[i][k].data_ptr<double>())));
      }
      const TrajectoryErrors none = trajectory_errors(b, a, Alignment::kNone);
      TrajectoryErrors sim3;
      try {
        sim3 = trajectory_errors(b, a, Alignment::kSim3);
      } catch (const DataError&) {  // a (nearly) static estimate: Sim(3) is degenerate, compare as is
        sim3 = none;
      }
      sum["ate_m"] += sim3.ate.rmse;
      sum["rte_m"] += sim3.rte.rmse;
      sum["rre_deg"] += sim3.rre.rmse;
      sum["ate_m_unaligned"] += none.ate.rmse;
      sum["rte_m_unaligned"] += none.rte.rmse;
      sum["rre_deg_unaligned"] += none.rre.rmse;
    }
    for (auto& [k, v] : sum) v /= static_cast<double>(n);
    return sum;
  }

  /// The static camera: the identity pose at every frame.
  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& gt) const override {
    const geometry::Vector9d identity = geometry::pose_to_9d(Eigen::Matrix4d::Identity());
    at::Tensor row = at::empty({9}, at::kFloat);
    for (int c = 0; c < 9; ++c) row[c] = static_cast<float>(identity[c]);
    return {{"static camera", {row.expand(gt.values.sizes()).contiguous(), gt.valid}}};
  }

  void write(ClipWriter& clip, const ClipSignal& signal) const override {
    const int64_t n = format_.num_frames;
    EGOM2P_CHECK(signal.values.defined() && signal.values.dim() == 2 && signal.values.size(0) == n &&
                     signal.values.size(1) == 9,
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
};

}  // namespace
}  // namespace egom2p::cam

EGOM2P_REGISTER_MODALITY(egom2p::cam::CamModality, "cam", "camera trajectory, 60 x 9 at 30 FPS: 6D rotation + translation");
