#include "framework/modality.h"
#include "models/modality_bases.h"

namespace egom2p::depth {
namespace {

// The depth modality: inverse depth, normalized per clip (DESIGN 4.1).
class DepthModality final : public models::VideoModalityBase {
 public:
  DepthModality() : VideoModalityBase(/*channels=*/1) { set_profile(Profile::kTiny); }
  std::string name() const override { return "depth"; }
};

}  // namespace
}  // namespace egom2p::depth

EGOM2P_REGISTER_MODALITY(egom2p::depth::DepthModality, "depth", "depth video, 16 frames of per-clip normalized inverse depth");
