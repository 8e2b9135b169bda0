#include "models/tokenizer_configs.h"

#include "framework/runtime/error.h"

#include <algorithm>

namespace egom2p::models {

VideoTokenizerConfig VideoTokenizerConfig::for_profile(Profile profile) {
  VideoTokenizerConfig c;
  // A 64000-way head is infeasible on CPU at tiny size (design.md §1.1): tiny uses 1000 codes.
  if (profile == Profile::kTiny) {
    c.fsq_levels = {8, 5, 5, 5};
    c.channels = 64;
    c.channel_mult = {1, 2};
    c.encoder_blocks = 1;
    c.decoder_blocks = 2;
    c.attention_resolutions = {};
  }
  return c;
}

void VideoTokenizerConfig::visit(ConfigVisitor& v) {
  v.key("temporal_compression", temporal_compression, "frames per latent frame (causal)").at_least(1);
  v.key("spatial_compression", spatial_compression, "pixels per latent cell, per side").at_least(1);
  v.key("fsq_levels", fsq_levels, "FSQ levels per latent channel; codebook = product").non_empty().at_least(2);
  v.key("input_channels", input_channels,
        "channels the network sees: 0 = the modality's own; depth may replicate its 1 channel to 3")
      .at_least(0);
  v.key("network", network,
        "conv: the Cosmos DV network (the keys below); cells: a per-cell MLP codec of each latent cell's pixels, "
        "no context across cells, which learns the cells' colour in a few hundred steps; cosmos: NVIDIA's released "
        "Cosmos DV network, module for module (what `import cosmos` writes; docs/official-weights.md), with the "
        "official clip handling")
      .one_of({"conv", "cells", "cosmos"});
  v.key("cell_hidden", cell_hidden, "hidden units of the cells network").at_least(1);
  v.key("channels", channels, "network width at the first level (conv)").at_least(1);
  v.key("channel_mult", channel_mult,
        "width multiplier per level; one spatial 2x down per level after the first, "
        "until the spatial compression is reached")
      .non_empty()
      .at_least(1);
  v.key("encoder_blocks", encoder_blocks, "residual blocks per encoder level").at_least(1);
  v.key("decoder_blocks", decoder_blocks, "residual blocks per decoder level (cosmos: encoder_blocks + 1)").at_least(1);
  v.key("z_channels", z_channels, "latent width before the 1x1 projection to the FSQ channels").at_least(1);
  v.key("attention_resolutions", attention_resolutions,
        "latent sides (after patching) at which a level's blocks also attend (spatial + causal temporal)");
  v.key("resolution", resolution,
        "cosmos: the nominal frame side that attention_resolutions refer to (side / patch, halved per level)")
      .at_least(1);
  v.key("patch_size", patch_size, "cosmos: Haar patch per axis (time, height, width)").at_least(1);
  v.key("legacy_mode", legacy_mode, "cosmos: the decoder's older choice of the levels that up-sample time");
  v.key("l1_weight", l1_weight, "weight of the L1 reconstruction loss").at_least(0);
  v.key("ssim_weight", ssim_weight, "weight of the structural loss 1 - SSIM (per frame)").at_least(0);
  v.key("gradient_weight", gradient_weight, "weight of the L1 loss on spatial image gradients").at_least(0);
  v.key("perceptual_network", perceptual_network,
        "TorchScript module mapping [N, 3, H, W] in [-1, 1] to features; empty = no perceptual loss");
  v.key("perceptual_weight", perceptual_weight, "weight of the perceptual feature loss").at_least(0);
  v.key("encode_precision", encode_precision,
        "fp32 | bf16: the encoder under bf16 autocast (tokens differ from fp32's where a latent sits on an "
        "FSQ rounding boundary; every stage encodes through the same setting); training follows "
        "tokenizer.train_precision")
      .one_of({"fp32", "bf16"});
  v.key("decode_precision", decode_precision,
        "fp32 | bf16: the decoder under bf16 autocast (norms and softmax stay fp32)")
      .one_of({"fp32", "bf16"});
  v.key("torchscript_encoder", torchscript_encoder,
        "a pretrained TorchScript encoder ([B, C, T, H, W] -> indices [B, t, h, w], e.g. Cosmos' encoder.jit); "
        "with torchscript_decoder it replaces the built-in network (inference only)");
  v.key("torchscript_decoder", torchscript_decoder, "the matching TorchScript decoder (indices -> [B, C, T', H, W])");
  if (v.reading() && torchscript_encoder.empty() != torchscript_decoder.empty())
    v.fail(torchscript_encoder.empty() ? "torchscript_encoder" : "torchscript_decoder",
           "set both torchscript_encoder and torchscript_decoder, or neither");
  if (v.reading() && network == "cosmos") {
    try {
      cosmos_layout(input_channels > 0 ? input_channels : 3).validate();
    } catch (const UsageError& e) {
      v.fail("network", e.what());
    }
  } else if (v.reading() && (temporal_compression < 2 || (temporal_compression & (temporal_compression - 1))))
    v.fail("temporal_compression",
           fmt::format("{} is not a power of two >= 2 (it is the Haar patch size)", temporal_compression));
  if (v.reading() && network != "cosmos" &&
      (spatial_compression % temporal_compression != 0 ||
       spatial_compression / temporal_compression > (int64_t{1} << (static_cast<int64_t>(channel_mult.size()) - 1))))
    v.fail("spatial_compression",
           fmt::format("{} must be the patch size {} times 2^k with k < the {} levels of channel_mult",
                       spatial_compression, temporal_compression, channel_mult.size()));
  if (v.reading() && codebook_size() > kMaxCodebookSize)
    v.fail("fsq_levels", fmt::format("codebook of {} codes exceeds the token database's {} "
                                     "(uint16 tokens)",
                                     codebook_size(), kMaxCodebookSize));
}

int64_t VideoTokenizerConfig::codebook_size() const {
  int64_t n = 1;
  for (int64_t l : fsq_levels) n *= l;
  return n;
}

std::vector<int64_t> VideoTokenizerConfig::grid(const VideoFormat& f) const {
  // H and W are padded to multiples of 16 (the two Haar levels and the encoder's strides).
  auto padded = [](int64_t x) { return (x + 15) / 16 * 16; };
  if (network == "cosmos") {
    int64_t t = 0;
    for (const CosmosWindow& w : cosmos_windows(f.num_frames)) t += w.latent_frames(temporal_compression);
    return {t, padded(f.height) / spatial_compression, padded(f.width) / spatial_compression};
  }
  const int64_t t = 1 + (f.num_frames - 1 + temporal_compression - 1) / temporal_compression;
  return {t, padded(f.height) / spatial_compression, padded(f.width) / spatial_compression};
}

std::vector<CosmosWindow> cosmos_windows(int64_t frames) {
  std::vector<CosmosWindow> out;
  for (int64_t start = 0; start < frames; start += kCosmosWindowFrames) {
    CosmosWindow w{start, std::min(kCosmosWindowFrames, frames - start)};
    const int64_t pad =
        (w.frames - 1) % kCosmosTemporalAlign == 0 ? 0 : kCosmosTemporalAlign - (w.frames - 1) % kCosmosTemporalAlign;
    w.pad_front = pad >> 1;
    w.pad_back = pad - w.pad_front;
    out.push_back(w);
  }
  return out;
}

CosmosLayout VideoTokenizerConfig::cosmos_layout(int64_t in_channels) const {
  CosmosLayout l;
  l.in_channels = in_channels;
  l.channels = channels;
  l.channels_mult = channel_mult;
  l.num_res_blocks = encoder_blocks;
  l.z_channels = z_channels;
  l.attn_resolutions = attention_resolutions;
  l.resolution = resolution;
  l.patch_size = patch_size;
  l.spatial_compression = spatial_compression;
  l.temporal_compression = temporal_compression;
  l.legacy_mode = legacy_mode;
  return l;
}

int64_t VideoTokenizerConfig::patch_levels() const {
  int64_t levels = 0;
  while ((int64_t{1} << levels) < temporal_compression) ++levels;
  return levels;
}

SequenceTokenizerConfig SequenceTokenizerConfig::for_profile(Profile profile) {
  SequenceTokenizerConfig c;
  if (profile == Profile::kTiny) {
    c.dim = 128;
    c.num_layers = 2;
    c.num_heads = 4;
  }
  return c;
}

void SequenceTokenizerConfig::visit(ConfigVisitor& v) {
  v.key("patch_size", patch_size, "samples per token (Conv1d kernel and stride)").at_least(1);
  v.key("codebook_size", codebook_size, "codes in the cosine-sim codebook").in_range(2, kMaxCodebookSize);
  v.key("code_dim", code_dim, "dimension of the code space").at_least(1);
  v.key("dim", dim, "transformer width").at_least(1);
  v.key("num_layers", num_layers, "transformer blocks in the encoder and in the decoder").at_least(1);
  v.key("num_heads", num_heads, "attention heads").at_least(1);
  v.key("normalize", normalize,
        "standardize each channel by the training clips' mean and std (stored with the weights); "
        "the loss is then measured in standardized units");
  v.key("velocity_weight", velocity_weight,
        "weight of an extra MSE on frame-to-frame differences: penalizes jitter, which the "
        "relative errors (RTE, RRE) see; 0 = the plain reconstruction loss")
      .at_least(0);
  v.key("signal_weight", signal_weight,
        "where the modality codes something other than its signal (modalities.cam.token_coding: motion): "
        "weight of an extra MSE of the decoded signal against the signal, so that the small errors of "
        "each coded step do not add up along the clip; 0 = the coded signal's loss alone")
      .at_least(0);
  v.key("codebook_updates_until", codebook_updates_until,
        "fraction of the training steps that update the codebook (EMA, dead-code re-seeding); the "
        "rest fit the encoder and decoder to the frozen codebook (1 = the whole run)")
      .in_range(0.0, 1.0);
  v.key("layout", layout,
        "egom2p: this project's network | official: the official EgoM2P tokenizer's (a residual tanh MLP of 4x "
        "width on the normalized blocks' output, channel-major output, codes as the codebook's rows), as "
        "`egom2p import vqvae` writes it")
      .one_of({"egom2p", "official"});
  if (v.reading() && dim % num_heads != 0)
    v.fail("num_heads", fmt::format("dim {} is not divisible by num_heads {}", dim, num_heads));
}

std::vector<int64_t> SequenceTokenizerConfig::grid(const StreamFormat& f) const {
  return {(f.num_frames - patch_size) / patch_size + 1};
}

}  // namespace egom2p::models
