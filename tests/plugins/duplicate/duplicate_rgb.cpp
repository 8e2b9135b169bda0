// Registers "rgb" a second time: egom2p must refuse it at start-up, naming both origins.
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "models/modality_bases.h"

namespace {

class ShadowRgb final : public egom2p::models::VideoModalityBase {
 public:
  ShadowRgb() : VideoModalityBase(3) { set_profile(egom2p::Profile::kTiny); }
  std::string name() const override { return "rgb"; }
  // Never called: the registration is refused before any instance is made.
  egom2p::ClipSignal read(const egom2p::Clip&) const override { throw egom2p::Error("fixture"); }
  void write(egom2p::ClipWriter&, const egom2p::ClipSignal&) const override { throw egom2p::Error("fixture"); }
};

}  // namespace

EGOM2P_REGISTER_MODALITY(ShadowRgb, "rgb", "a second rgb (must be refused)");
