#pragma once
// The encoder and decoder of NVIDIA's Cosmos DV video tokenizer (the official
// cosmos_tokenizer/modules/layers3d.py EncoderFactorized / DecoderFactorized) with its module
// tree: `conv_in`, `down.<i>.block.<j>`, `down.<i>.attn.<j>`, `down.<i>.downsample`,
// `mid.block_1`, `mid.attn_1`, `mid.block_2`, `norm_out`, `conv_out` (and `up.<i>` in the
// decoder), so that the released weights load under their own names. Inputs and outputs are the
// Haar bands of the clip, channels-last [B, t, h, w, C].

#include "models/cosmos_layers.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace egom2p::models {

/// The settings the Cosmos network is built from (the official DV config's keys).
struct CosmosLayout {
  int64_t in_channels = 3;  // video channels (the patcher multiplies by patch^3)
  int64_t channels = 128;   // base width
  std::vector<int64_t> channels_mult{2, 4, 4};
  int64_t num_res_blocks = 2;  // per encoder level; the decoder has one more
  int64_t z_channels = 16;
  std::vector<int64_t> attn_resolutions{32};  // nominal sides (from `resolution`) whose levels attend
  int64_t resolution = 1024;                  // the nominal input side the attention sides refer to
  int64_t patch_size = 4;                     // Haar patch per axis (time, height, width)
  int64_t spatial_compression = 8, temporal_compression = 4;
  bool legacy_mode = false;  // the decoder's older choice of temporal up-sampling levels

  int64_t levels() const { return static_cast<int64_t>(channels_mult.size()); }
  int64_t band_channels() const { return in_channels * patch_size * patch_size * patch_size; }
  int64_t patch_levels() const;    // log2(patch_size): the Haar levels
  int64_t spatial_steps() const;   // log2(spatial_compression / patch_size)
  int64_t temporal_steps() const;  // log2(temporal_compression / patch_size)
  /// Whether encoder level i (decoder level i) has attention blocks.
  bool encoder_attends(int64_t level) const;
  bool decoder_attends(int64_t level) const;
  /// {spatial, temporal} of the encoder's downsample after level i / the decoder's upsample of level i.
  std::pair<bool, bool> downsamples(int64_t level) const;
  std::pair<bool, bool> upsamples(int64_t level) const;
  /// UsageError naming the setting when the layout is not one Cosmos builds.
  void validate() const;
};

/// One level: `block` res blocks, `attn` attention pairs after each (or none), and the level's
/// `downsample` (encoder) or `upsample` (decoder) when it has one.
class CosmosLevelImpl : public torch::nn::Module {
 public:
  CosmosLevelImpl(int64_t in, int64_t out, int64_t blocks, bool attends);
  at::Tensor forward(at::Tensor x);
  void add_downsample(int64_t channels, std::pair<bool, bool> spatial_temporal);
  void add_upsample(int64_t channels, std::pair<bool, bool> spatial_temporal);

 private:
  torch::nn::ModuleList block_{nullptr}, attn_{nullptr};
  CosmosDownsample downsample_{nullptr};
  CosmosUpsample upsample_{nullptr};
};
TORCH_MODULE(CosmosLevel);

/// block_1, attn_1 (spatial + temporal attention), block_2.
class CosmosMidImpl : public torch::nn::Module {
 public:
  explicit CosmosMidImpl(int64_t channels);
  at::Tensor forward(const at::Tensor& x);

 private:
  CosmosResBlock block_1_{nullptr}, block_2_{nullptr};
  torch::nn::Sequential attn_1_{nullptr};
};
TORCH_MODULE(CosmosMid);

class CosmosEncoderImpl : public torch::nn::Module {
 public:
  explicit CosmosEncoderImpl(const CosmosLayout& layout);
  /// Haar bands [B, t, h, w, band_channels] -> latents [B, t', h', w', z_channels].
  at::Tensor forward(const at::Tensor& bands);

 private:
  torch::nn::Sequential conv_in_{nullptr}, conv_out_{nullptr};
  torch::nn::ModuleList down_{nullptr};
  CosmosMid mid_{nullptr};
  CosmosNorm norm_out_{nullptr};
};
TORCH_MODULE(CosmosEncoder);

class CosmosDecoderImpl : public torch::nn::Module {
 public:
  explicit CosmosDecoderImpl(const CosmosLayout& layout);
  /// Latents [B, t, h, w, z_channels] -> Haar bands [B, t', h', w', band_channels].
  at::Tensor forward(const at::Tensor& z);

 private:
  torch::nn::Sequential conv_in_{nullptr}, conv_out_{nullptr};
  torch::nn::ModuleList up_{nullptr};  // index = level; run from the last
  CosmosMid mid_{nullptr};
  CosmosNorm norm_out_{nullptr};
};
TORCH_MODULE(CosmosDecoder);

}  // namespace egom2p::models
