// Registers "rgb" a second time: egom2p must refuse it at start-up, naming both origins.
#include "framework/modality.h"
#include "models/modality_bases.h"

namespace {

class ShadowRgb final : public egom2p::models::VideoModalityBase {
 public:
  ShadowRgb() : VideoModalityBase(3) { set_profile(egom2p::Profile::kTiny); }
  std::string name() const override { return "rgb"; }
};

}  // namespace

EGOM2P_REGISTER_MODALITY(ShadowRgb, "rgb", "a second rgb (must be refused)");
