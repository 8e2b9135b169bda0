#pragma once
// The video tokenizer of `network: cosmos`: NVIDIA's Cosmos DV network (models/cosmos_network.h)
// with the official pipeline's clip handling, so that the released Cosmos-0.1-Tokenizer-DV4x8x8
// weights give the ids and videos of the official code. A clip [B, T, C, H, W] in [-1, 1] is cut
// into windows of 17 frames; each is padded to 1 + a multiple of 8 frames (its first and last
// frames repeated) and to sides of multiples of 16 (black), Haar-patched, encoded, projected to
// the FSQ channels (`quant_conv`) and quantized; decoding inverts it and crops the padding away.
// A one-channel modality (depth) is shown to the network as an 8-bit grey video on three
// channels, as the official depth tokenization prepares it, and decoded as the channels' mean.

#include "framework/modality/tokenizer.h"
#include "models/cosmos_network.h"
#include "models/fsq_quantizer.h"
#include "models/video_tokenizer.h"

#include <memory>

namespace egom2p::models {

class CosmosTokenizer final : public Tokenizer {
 public:
  explicit CosmosTokenizer(const VideoTokenizerOptions& options);

  at::Tensor encode(const at::Tensor& x, const at::Tensor& mask) override;
  at::Tensor decode(const at::Tensor& tokens) override;
  int64_t codebook_size() const override { return fsq_->codebook_size(); }
  at::Tensor code_vectors() override;
  std::vector<int64_t> grid() const override { return grid_; }
  TokenizerLoss loss(const at::Tensor& x, const at::Tensor& mask) override;
  void set_feature_network(std::shared_ptr<FeatureNetwork> network) { perceptual_ = std::move(network); }

  /// The ids of a clip as the official encoder gives them: [B, t, h, w].
  at::Tensor encode_ids(const at::Tensor& x, const at::Tensor& mask);
  /// The official decoder's output for ids [B, t, h, w] of one window: [B, 3, frames, H', W'] in
  /// [-1, 1] before cropping (what decoder.jit returns).
  at::Tensor decode_window(const at::Tensor& ids);
  /// Tokens [B, num_tokens] -> the official pipeline's uint8 frames [B, T, H, W, 3] (depth: grey).
  at::Tensor decode_frames(const at::Tensor& tokens);
  /// Encoder input of one window, as the official pipeline builds it: [B, net channels, T', H', W'].
  at::Tensor window_input(const at::Tensor& x, const CosmosWindow& w) const;
  const VideoTokenizerOptions& options() const { return options_; }
  int64_t network_channels() const { return net_channels_; }

 private:
  at::Tensor signal_input(const at::Tensor& x, const at::Tensor& mask) const;  // [B, T, net C, H, W]
  at::Tensor window_latents(const at::Tensor& in, const CosmosWindow& w);      // [B, t, h, w, q] before FSQ
  at::Tensor codes_of_tokens(const at::Tensor& tokens) const;                  // [B, n] -> [B, t, h, w, q]
  at::Tensor decoded_video(const at::Tensor& codes);      // one window's codes -> [B, net C, T', H', W']
  at::Tensor reconstruct_video(const at::Tensor& codes);  // whole clip -> [B, net C, T, H, W]
  at::Tensor reconstruct(const at::Tensor& codes);  // whole clip -> the signal [B, T, C, H, W]  // codes [B, t, h, w,
                                                    // q] of the whole clip -> signal

  VideoTokenizerOptions options_;
  int64_t net_channels_, pad_top_, pad_left_, padded_h_, padded_w_, patch_levels_;
  std::vector<CosmosWindow> windows_;
  std::vector<int64_t> grid_, window_latents_;  // latent frames per window
  CosmosEncoder encoder_{nullptr};
  CosmosDecoder decoder_{nullptr};
  CosmosConv quant_conv_{nullptr}, post_quant_conv_{nullptr};
  FsqQuantizer fsq_{nullptr};
  std::shared_ptr<FeatureNetwork> perceptual_;
};

/// Video [B, T, 3, H, W] in [-1, 1] -> uint8 frames [B, T, H, W, 3], as the official
/// tensor2numpy converts: (x + 1) / 2 clamped to [0, 1], * 255 + 0.5, truncated.
at::Tensor cosmos_uint8_frames(const at::Tensor& video);

}  // namespace egom2p::models
