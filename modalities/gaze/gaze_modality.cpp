#include "data/clip_streams.h"
#include "framework/clip_signal.h"
#include "modalities/gaze/gaze_metrics.h"
#include "framework/modality.h"
#include "models/modality_bases.h"

#include <ATen/ATen.h>

namespace egom2p::gaze {
namespace {

// The gaze modality: gaze points x, y in [0, 1] with validity (DESIGN 4.1). The stream file is
// the generic one of the base (gaze.csv, t,x,y,valid); invalid rows stay in the clip, marked.
class GazeModality final : public models::SequenceModalityBase {
 public:
  GazeModality() : SequenceModalityBase(/*channels=*/2) { set_profile(Profile::kTiny); }
  std::string name() const override { return "gaze"; }

 protected:
  std::vector<std::string> csv_columns() const override { return data::gaze_csv_columns(); }
  bool csv_has_valid() const override { return true; }
  bool masked_reconstruction() const override { return true; }

 public:
  std::map<std::string, double> metrics(const ClipSignal& pred, const ClipSignal& gt) const override {
    return {{"mse", mse(pred.values, gt.values, gt.valid)}};
  }

  /// Centre gaze: (0.5, 0.5) at every frame.
  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& gt) const override {
    return {{"centre gaze", {at::full(gt.values.sizes(), 0.5, at::kFloat), gt.valid}}};
  }
};

}  // namespace
}  // namespace egom2p::gaze

EGOM2P_REGISTER_MODALITY(egom2p::gaze::GazeModality, "gaze", "2D eye gaze, 60 x 2 at 30 FPS, normalized image coordinates");
