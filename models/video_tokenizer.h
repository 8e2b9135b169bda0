#pragma once
// The discrete video tokenizer (design.md §5.2, the Cosmos DV design): Haar patching, a causal
// factorized-3D conv encoder with spatial downsampling and a mid block with spatial and causal
// temporal attention, a 1x1 projection to the FSQ channels, FSQ, and the mirrored decoder.
// Signals are the video modalities' [B, T, C, H, W] in [-1, 1]; tokens are [B, t * h * w]
// in (t, h, w) order with t = 1 + ceil((T - 1) / 4).

#include "framework/modality/tokenizer.h"
#include "models/causal_conv3d.h"
#include "models/cell_codec.h"
#include "models/fsq_quantizer.h"
#include "models/tokenizer_configs.h"

#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>

#include <memory>

namespace egom2p::models {

/// A video signal's validity ([B, T] per frame, or [B, T, 1, H, W] per pixel) as a bool mask
/// of x's shape [B, T, C, H, W].
at::Tensor video_mask(const at::Tensor& mask, const at::Tensor& x);

struct VideoTokenizerOptions {
  int64_t channels = 3;  // the modality's: 3 rgb, 1 depth
  int64_t frames = 16, height = 64, width = 64;
  VideoTokenizerConfig config;
};

/// An optional perceptual loss network (TorchScript), loaded by the caller.
class FeatureNetwork {
 public:
  virtual ~FeatureNetwork() = default;
  /// [N, 3, H, W] in [-1, 1] -> features (any shape, compared by MSE).
  virtual at::Tensor features(const at::Tensor& images) = 0;
};

class VideoTokenizer final : public Tokenizer {
 public:
  explicit VideoTokenizer(const VideoTokenizerOptions& options);

  at::Tensor encode(const at::Tensor& x, const at::Tensor& mask) override;
  at::Tensor decode(const at::Tensor& tokens) override;
  int64_t codebook_size() const override { return fsq_->codebook_size(); }
  at::Tensor code_vectors() override;  // the FSQ level coordinates in [-1, 1]
  std::vector<int64_t> grid() const override { return grid_; }
  TokenizerLoss loss(const at::Tensor& x, const at::Tensor& mask) override;

  /// Reconstruction through the quantizer (straight-through), as training sees it.
  struct Forward {
    at::Tensor reconstruction;  // [B, T, C, H, W]
    at::Tensor indices;         // [B, t, h, w]
  };
  Forward forward(const at::Tensor& x, const at::Tensor& mask);
  void set_feature_network(std::shared_ptr<FeatureNetwork> network) { perceptual_ = std::move(network); }
  const VideoTokenizerOptions& options() const { return options_; }

 private:
  at::Tensor latents(const at::Tensor& x, const at::Tensor& mask);  // [B, t, h, w, fsq channels]
  at::Tensor reconstruct(const at::Tensor& codes);                  // [B, t, h, w, fsq channels] -> signal

  VideoTokenizerOptions options_;
  int64_t net_channels_, padded_h_, padded_w_, levels_;
  int64_t cell_side_ = 1;  // Haar patches per latent cell side (network: cells)
  std::vector<int64_t> grid_;
  FactorizedConv3d enc_in_{nullptr}, enc_out_{nullptr}, dec_in_{nullptr}, dec_out_{nullptr};
  torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};  // levels and mid blocks, in order
  FrameNorm enc_norm_{nullptr}, dec_norm_{nullptr};
  torch::nn::Linear quant_conv_{nullptr}, post_quant_conv_{nullptr};  // the 1x1x1 convs
  CellCodec cells_{nullptr};  // network: cells (the conv modules above stay null)
  FsqQuantizer fsq_{nullptr};
  std::shared_ptr<FeatureNetwork> perceptual_;
};

/// The video tokenizers' training loss of a reconstruction [B, T, C, H, W] of x: L1 plus the
/// configured structural (1 - SSIM), gradient and perceptual terms, over the valid pixels; stats
/// include the codebook usage of `indices`. `training`: counts are summed over data-parallel ranks.
TokenizerLoss video_reconstruction_loss(const VideoTokenizerConfig& c, const at::Tensor& x, const at::Tensor& mask,
                                        const at::Tensor& reconstruction, const at::Tensor& indices,
                                        int64_t codebook_size, FeatureNetwork* perceptual, bool training);

}  // namespace egom2p::models
