#include "models/cosmos_tokenizer.h"

#include "framework/runtime/error.h"
#include "framework/training/autocast_scope.h"
#include "models/causal_conv3d.h"
#include "models/haar_patcher.h"

#include <torch/torch.h>

namespace egom2p::models {
namespace F = torch::nn::functional;

CosmosTokenizer::CosmosTokenizer(const VideoTokenizerOptions& o) : options_(o) {
  const VideoTokenizerConfig& c = o.config;
  net_channels_ = c.input_channels > 0 ? c.input_channels : o.channels;
  EGOM2P_CHECK(net_channels_ == o.channels || (o.channels == 1 && net_channels_ == 3), UsageError,
               "cosmos tokenizer: input_channels {} for a {}-channel modality (1 -> 3 replicates)", net_channels_,
               o.channels);
  const auto align = [](int64_t side) {
    return (side + kCosmosSpatialAlign - 1) / kCosmosSpatialAlign * kCosmosSpatialAlign;
  };
  padded_h_ = align(o.height);
  padded_w_ = align(o.width);
  pad_top_ = (padded_h_ - o.height) >> 1;
  pad_left_ = (padded_w_ - o.width) >> 1;
  const CosmosLayout layout = c.cosmos_layout(net_channels_);
  layout.validate();
  patch_levels_ = layout.patch_levels();
  EGOM2P_CHECK(padded_h_ % c.spatial_compression == 0 && padded_w_ % c.spatial_compression == 0, UsageError,
               "cosmos tokenizer: spatial_compression {} does not divide the padded frame {}x{}", c.spatial_compression,
               padded_w_, padded_h_);
  windows_ = cosmos_windows(o.frames);
  for (const CosmosWindow& w : windows_) window_latents_.push_back(w.latent_frames(c.temporal_compression));
  grid_ = c.grid(VideoFormat{o.frames, 8.0, o.height, o.width});
  const int64_t q = static_cast<int64_t>(c.fsq_levels.size());
  encoder_ = register_module("encoder", CosmosEncoder(layout));
  quant_conv_ = register_module("quant_conv", CosmosConv(CosmosConvOptions(c.z_channels, q)));
  post_quant_conv_ = register_module("post_quant_conv", CosmosConv(CosmosConvOptions(q, c.z_channels)));
  decoder_ = register_module("decoder", CosmosDecoder(layout));
  fsq_ = register_module("fsq", FsqQuantizer(c.fsq_levels));
}

at::Tensor CosmosTokenizer::signal_input(const at::Tensor& x, const at::Tensor& mask) const {
  const VideoTokenizerOptions& o = options_;
  EGOM2P_CHECK(
      x.dim() == 5 && x.size(1) == o.frames && x.size(2) == o.channels && x.size(3) == o.height && x.size(4) == o.width,
      DataError, "cosmos tokenizer: expected [B, {}, {}, {}, {}] input", o.frames, o.channels, o.height, o.width);
  at::Tensor in = x.to(at::kFloat);
  if (mask.defined()) in = torch::where(video_mask(mask, x), in, torch::zeros_like(in));
  if (net_channels_ == o.channels) return in;
  // Depth as legacy_depth_video_cli.py hands it to Cosmos: (value in [0, 1] * 255) as uint8 grey
  // (truncated; the small margin keeps values that are already 8-bit levels on their level).
  const at::Tensor grey = ((in + 1) * 127.5 + 1e-3).floor_().clamp_(0, 255);
  return (grey / 255.0 * 2.0 - 1.0).expand({-1, -1, net_channels_, -1, -1});
}

at::Tensor CosmosTokenizer::window_input(const at::Tensor& x, const CosmosWindow& w) const {
  at::Tensor clip = x.narrow(1, w.start, w.frames);  // [B, n, C, H, W]
  const int64_t last = w.frames - 1;
  clip = at::cat({clip.narrow(1, 0, 1).expand({-1, w.pad_front, -1, -1, -1}), clip,
                  clip.narrow(1, last, 1).expand({-1, w.pad_back, -1, -1, -1})},
                 1);
  const int64_t bottom = padded_h_ - options_.height - pad_top_, right = padded_w_ - options_.width - pad_left_;
  if (pad_top_ + bottom + pad_left_ + right > 0)  // black: uint8 0 is -1
    clip = F::pad(clip, F::PadFuncOptions({pad_left_, right, pad_top_, bottom}).value(-1.0));
  return clip.permute({0, 2, 1, 3, 4}).contiguous();  // [B, C, T', H', W']
}

at::Tensor CosmosTokenizer::window_latents(const at::Tensor& in, const CosmosWindow& w) {
  return quant_conv_(encoder_(to_channels_last_video(haar_patch(window_input(in, w), patch_levels_))));
}

at::Tensor CosmosTokenizer::encode_ids(const at::Tensor& x, const at::Tensor& mask) {
  const at::Tensor in = signal_input(x, mask);
  std::vector<at::Tensor> ids;
  for (const CosmosWindow& w : windows_) {
    at::Tensor z;
    {  // The tokenizer's own precision, whatever the caller's autocast state.
      AutocastScope autocast(options_.config.encode_precision == "bf16");
      z = window_latents(in, w);
    }
    ids.push_back(fsq_->forward(z.to(at::kFloat)).indices);
  }
  return at::cat(ids, 1);
}

at::Tensor CosmosTokenizer::encode(const at::Tensor& x, const at::Tensor& mask) {
  return encode_ids(x, mask).flatten(1);
}

at::Tensor CosmosTokenizer::decoded_video(const at::Tensor& codes) {
  at::Tensor bands;
  {
    AutocastScope autocast(options_.config.decode_precision == "bf16");
    bands = decoder_(post_quant_conv_(codes));
  }
  return haar_unpatch(from_channels_last_video(bands.to(at::kFloat)), patch_levels_);
}

at::Tensor CosmosTokenizer::decode_window(const at::Tensor& ids) {
  EGOM2P_CHECK(ids.dim() == 4, DataError, "cosmos tokenizer: expected ids [B, t, h, w]");
  return decoded_video(fsq_->codes_of(ids));
}

at::Tensor CosmosTokenizer::reconstruct(const at::Tensor& codes) {
  at::Tensor h = reconstruct_video(codes);
  if (net_channels_ != options_.channels) h = h.mean(1, /*keepdim=*/true);
  return h.permute({0, 2, 1, 3, 4});  // [B, T, C, H, W]
}

at::Tensor CosmosTokenizer::codes_of_tokens(const at::Tensor& tokens) const {
  const int64_t n = grid_[0] * grid_[1] * grid_[2];
  EGOM2P_CHECK(tokens.dim() == 2 && tokens.size(1) == n, DataError, "cosmos tokenizer: expected [B, {}] tokens", n);
  return fsq_->codes_of(tokens.view({tokens.size(0), grid_[0], grid_[1], grid_[2]}));
}

at::Tensor CosmosTokenizer::decode_frames(const at::Tensor& tokens) {
  const at::Tensor video = reconstruct_video(codes_of_tokens(tokens));
  at::Tensor frames = cosmos_uint8_frames(video.permute({0, 2, 1, 3, 4}));  // [B, T, H, W, 3]
  // Depth as the official decode_tok_vid writes it: the channels' mean, truncated to uint8.
  if (net_channels_ != options_.channels)
    frames = frames.to(at::kFloat).mean(-1, /*keepdim=*/true).floor().to(at::kByte).expand_as(frames).contiguous();
  return frames;
}

at::Tensor cosmos_uint8_frames(const at::Tensor& video) {
  EGOM2P_CHECK(video.dim() == 5 && video.size(2) == 3, DataError, "cosmos frames: expected [B, T, 3, H, W] video");
  const at::Tensor scaled = ((video.to(at::kFloat) + 1.0) / 2.0).clamp(0, 1) * 255.0 + 0.5;
  return scaled.to(at::kByte).permute({0, 1, 3, 4, 2}).contiguous();
}

at::Tensor CosmosTokenizer::reconstruct_video(const at::Tensor& codes) {
  const VideoTokenizerOptions& o = options_;
  std::vector<at::Tensor> parts;
  int64_t t0 = 0;
  for (size_t i = 0; i < windows_.size(); ++i) {
    const CosmosWindow& w = windows_[i];
    const at::Tensor video = decoded_video(codes.narrow(1, t0, window_latents_[i]));
    t0 += window_latents_[i];
    parts.push_back(video.narrow(2, w.pad_front, w.frames).narrow(3, pad_top_, o.height).narrow(4, pad_left_, o.width));
  }
  return at::cat(parts, 2);  // [B, net C, T, H, W]
}

at::Tensor CosmosTokenizer::decode(const at::Tensor& tokens) { return reconstruct(codes_of_tokens(tokens)); }

at::Tensor CosmosTokenizer::code_vectors() {
  torch::NoGradGuard no_grad;
  return fsq_->codes_of(torch::arange(fsq_->codebook_size(), torch::kLong)).cpu();
}

TokenizerLoss CosmosTokenizer::loss(const at::Tensor& x, const at::Tensor& mask) {
  // The reconstruction through the quantizer, straight-through, as training sees it.
  const at::Tensor in = signal_input(x, mask);
  std::vector<at::Tensor> codes, ids;
  for (const CosmosWindow& w : windows_) {
    const FsqQuantizerImpl::Output q = fsq_->forward(window_latents(in, w).to(at::kFloat));
    codes.push_back(q.codes);
    ids.push_back(q.indices);
  }
  const at::Tensor rec = reconstruct(at::cat(codes, 1));
  return video_reconstruction_loss(options_.config, x, mask, rec, at::cat(ids, 1), codebook_size(), perceptual_.get(),
                                   is_training());
}

}  // namespace egom2p::models
