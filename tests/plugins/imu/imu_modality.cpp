// Example out-of-tree modality: a 6-axis IMU (accelerometer + gyroscope) stream of 60 samples at
// 30 FPS per 2 s clip, tokenized like gaze and camera by the Transformer VQ-VAE.
#include "framework/modality/modality.h"
#include "models/modality_bases.h"

namespace egom2p::imu {
namespace {

class ImuModality final : public models::SequenceModalityBase {
 public:
  ImuModality() : SequenceModalityBase(/*channels=*/6) { set_profile(Profile::kTiny); }
  std::string name() const override { return "imu"; }
};

}  // namespace
}  // namespace egom2p::imu

EGOM2P_REGISTER_MODALITY(egom2p::imu::ImuModality, "imu", "6-axis IMU, 60 x 6 at 30 FPS (example out-of-tree plugin)");
