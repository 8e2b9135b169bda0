#pragma once
// Config sections of the tokenizers, and the token grids they imply (design.md §1.1, 5).
// The networks themselves arrive with the tokenizer issues; these structs fix the keys
// and the layout arithmetic every later stage relies on.

#include "framework/config/config_visitor.h"
#include "framework/modality/modality.h"
#include "models/cosmos_network.h"

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::models {

/// Discrete video tokenizer, Cosmos DV style (design.md §5.2): causal temporal compression,
/// spatial compression, FSQ quantization.
struct VideoTokenizerConfig {
  int64_t temporal_compression = 4;                   // latent frames = 1 + ceil((T-1)/4)
  int64_t spatial_compression = 8;                    // per side, after padding to 16
  std::vector<int64_t> fsq_levels{8, 8, 8, 5, 5, 5};  // codebook = product (64000)
  // Network (Cosmos DV sizes by default; tiny is smaller). "conv": the Cosmos DV network;
  // "cells": a per-cell MLP codec (models/cell_codec.h), which learns each cell's colour within
  // a CPU budget where the conv network does not (docs/tokenizers.md).
  std::string network = "conv";
  int64_t cell_hidden = 512;                       // the cell codec's hidden units
  int64_t input_channels = 0;                      // 0: the modality's channels; depth may use 3 (replicated)
  int64_t channels = 128;                          // width of the first level
  std::vector<int64_t> channel_mult{2, 4, 4};      // width per level = channels * mult
  int64_t encoder_blocks = 2;                      // res blocks per level (encoder)
  int64_t decoder_blocks = 3;                      // res blocks per level (decoder)
  int64_t z_channels = 16;                         // latent width before the 1x1 conv to FSQ
  std::vector<int64_t> attention_resolutions{32};  // latent sides whose levels attend
  // Loss of our own training (design.md §5.2).
  double l1_weight = 1.0;
  double ssim_weight = 0.2;        // structural term: 1 - SSIM
  double gradient_weight = 0.0;    // L1 of the spatial image gradients
  std::string perceptual_network;  // TorchScript feature network (optional): L2 of its features
  double perceptual_weight = 0.1;
  // Encoding (tokenize, and eval / predict's conditions): "bf16" runs the encoder's convolutions
  // and matmuls under bf16 autocast, ~2x faster here; FSQ rounds in fp32 either way.
  std::string encode_precision = "fp32";
  std::string decode_precision = "fp32";
  // network: cosmos (the released Cosmos DV tokenizers' settings; the keys above give the widths).
  int64_t resolution = 1024;
  int64_t patch_size = 4;
  bool legacy_mode = false;
  // A pretrained TorchScript pair instead of the built-in network (inference only).
  std::string torchscript_encoder, torchscript_decoder;

  static VideoTokenizerConfig for_profile(Profile profile);
  void visit(ConfigVisitor& v);
  int64_t codebook_size() const;
  /// {latent frames, h, w} for a clip of the given format.
  std::vector<int64_t> grid(const VideoFormat& format) const;
  /// Haar levels of the patcher: log2 of the temporal compression (patch 4 -> 2 levels).
  int64_t patch_levels() const;
  /// network: cosmos: the network's settings for `in_channels` video channels.
  CosmosLayout cosmos_layout(int64_t in_channels) const;
};

/// The official Cosmos pipeline's clip handling (cosmos_tokenizer/video_lib.py, utils.py): a clip
/// is cut into windows of 17 frames, each padded to 1 + a multiple of 8 frames by repeating its
/// first (pad_front) and last (pad_back) frames, and its sides to multiples of 16 with black.
inline constexpr int64_t kCosmosWindowFrames = 17;
inline constexpr int64_t kCosmosTemporalAlign = 8;
inline constexpr int64_t kCosmosSpatialAlign = 16;
struct CosmosWindow {
  int64_t start = 0, frames = 0;
  int64_t pad_front = 0, pad_back = 0;
  /// Latent frames of the padded window: 1 + (padded frames - 1) / temporal_compression.
  int64_t latent_frames(int64_t temporal_compression) const {
    return 1 + (frames + pad_front + pad_back - 1) / temporal_compression;
  }
};
std::vector<CosmosWindow> cosmos_windows(int64_t frames);

/// Transformer VQ-VAE for short streams (design.md §5.1): Conv1d patching, cosine-sim codebook.
struct SequenceTokenizerConfig {
  int64_t patch_size = 2;       // Conv1d kernel = stride: 60 samples -> 30 tokens
  int64_t codebook_size = 256;  // codes
  int64_t code_dim = 32;        // code space after the 1x1 projection
  int64_t dim = 768;            // transformer width
  int64_t num_layers = 12;      // transformer blocks (encoder; the decoder mirrors it)
  int64_t num_heads = 12;
  bool normalize = true;                // standardize each channel by the training clips' mean / std
  double velocity_weight = 0.0;         // weight of an MSE on frame-to-frame differences (0 = off)
  double signal_weight = 0.0;           // with a coding (the camera's motion): weight of an MSE of the decoded signal
  double codebook_updates_until = 1.0;  // fraction of the training steps that update the codebook
  // egom2p | official: the official EgoM2P tokenizer's network (egom2p/vq/models/cam_transformer.py:
  // no norm after the blocks, a residual tanh MLP of 4x width, the decoder's output channel-major,
  // the codebook's rows as they are for codes), which its imported weights need.
  std::string layout = "egom2p";

  static SequenceTokenizerConfig for_profile(Profile profile);
  void visit(ConfigVisitor& v);
  /// {tokens} for a stream of the given format.
  std::vector<int64_t> grid(const StreamFormat& format) const;
};

/// Largest codebook the token database stores (uint16 on disk, design.md §6).
inline constexpr int64_t kMaxCodebookSize = 65536;

}  // namespace egom2p::models
