#pragma once
// A pretrained video tokenizer supplied as a TorchScript encoder / decoder pair, as Cosmos
// distributes them (`encoder.jit`, `decoder.jit`; design.md §5.2). Checked at load: both files load,
// their operators run, and a probe clip comes back with the token grid and frame size the
// modality's config expects. Inference only: it cannot be trained here.

#include "framework/modality/tokenizer.h"

#include <memory>
#include <string>

namespace egom2p::models {

struct TorchScriptTokenizerOptions {
  std::string encoder_path, decoder_path;
  int64_t channels = 3, frames = 16, height = 64, width = 64;
  std::vector<int64_t> grid;  // expected {t, h, w}
  int64_t codebook_size = 64000;
};

class TorchScriptTokenizer final : public Tokenizer {
 public:
  explicit TorchScriptTokenizer(const TorchScriptTokenizerOptions& options);
  ~TorchScriptTokenizer() override;

  /// x: [B, T, C, H, W] in [-1, 1]; the encoder gets [B, C, T, H, W] (a 1-channel signal is
  /// replicated to 3) and returns indices [B, t, h, w] or a tuple whose first element they are.
  at::Tensor encode(const at::Tensor& x, const at::Tensor& mask) override;
  at::Tensor decode(const at::Tensor& tokens) override;
  int64_t codebook_size() const override { return options_.codebook_size; }
  std::vector<int64_t> grid() const override { return options_.grid; }
  TokenizerLoss loss(const at::Tensor& x, const at::Tensor& mask) override;

 private:
  struct Modules;
  TorchScriptTokenizerOptions options_;
  std::unique_ptr<Modules> modules_;
};

class FeatureNetwork;  // models/video_tokenizer.h

/// A user-supplied TorchScript feature network for the perceptual loss ([N, 3, H, W] in [-1, 1]
/// -> features); checked at load on a probe batch. Its weights are frozen.
std::shared_ptr<FeatureNetwork> load_feature_network(const std::string& path, int64_t height, int64_t width);

}  // namespace egom2p::models
