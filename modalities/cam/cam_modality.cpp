#include "framework/modality.h"
#include "models/modality_bases.h"

namespace egom2p::cam {
namespace {

// The cam modality: camera-to-world poses relative to the first frame, OpenCV axes (DESIGN 4.1).
class CamModality final : public models::SequenceModalityBase {
 public:
  CamModality() : SequenceModalityBase(/*channels=*/9) { set_profile(Profile::kTiny); }
  std::string name() const override { return "cam"; }
};

}  // namespace
}  // namespace egom2p::cam

EGOM2P_REGISTER_MODALITY(egom2p::cam::CamModality, "cam", "camera trajectory, 60 x 9 at 30 FPS: 6D rotation + translation");
