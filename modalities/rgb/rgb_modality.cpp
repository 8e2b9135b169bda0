#include "framework/modality.h"
#include "models/modality_bases.h"

namespace egom2p::rgb {
namespace {

// The rgb modality: colour frames of the head-mounted camera.
class RgbModality final : public models::VideoModalityBase {
 public:
  RgbModality() : VideoModalityBase(/*channels=*/3) { set_profile(Profile::kTiny); }
  std::string name() const override { return "rgb"; }
};

}  // namespace
}  // namespace egom2p::rgb

EGOM2P_REGISTER_MODALITY(egom2p::rgb::RgbModality, "rgb", "RGB video, 16 frames at 8 FPS in [-1, 1]");
