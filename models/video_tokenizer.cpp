#include "models/video_tokenizer.h"

#include "framework/distributed/collectives.h"
#include "framework/runtime/error.h"
#include "framework/training/autocast_scope.h"
#include "models/haar_patcher.h"
#include "models/ssim.h"

#include <torch/torch.h>

namespace egom2p::models {
namespace F = torch::nn::functional;
namespace {

// Mid block: res, spatial attention, causal temporal attention, res.
void add_mid_block(torch::nn::Sequential& seq, int64_t channels) {
  seq->push_back(CausalResBlock(channels, channels));
  seq->push_back(VideoAttention(channels, /*temporal=*/false));
  seq->push_back(VideoAttention(channels, /*temporal=*/true));
  seq->push_back(CausalResBlock(channels, channels));
}

// One level's res blocks (width -> out), each followed by spatial + causal temporal attention
// when the level's side is one of the attention resolutions. Returns the new width.
int64_t add_level(torch::nn::Sequential& seq, const VideoTokenizerConfig& c, int64_t blocks, int64_t width, int64_t out,
                  int64_t side) {
  const auto& sides = c.attention_resolutions;
  const bool attend = std::find(sides.begin(), sides.end(), side) != sides.end();
  for (int64_t b = 0; b < blocks; ++b, width = out) {
    seq->push_back(CausalResBlock(width, out));
    if (attend) {
      seq->push_back(VideoAttention(out, /*temporal=*/false));
      seq->push_back(VideoAttention(out, /*temporal=*/true));
    }
  }
  return width;
}

}  // namespace

at::Tensor video_mask(const at::Tensor& mask, const at::Tensor& x) {
  at::Tensor m = mask.to(torch::kBool);
  while (m.dim() < x.dim()) m = m.unsqueeze(-1);
  EGOM2P_CHECK(m.dim() == x.dim(), DataError, "video tokenizer: a [{}]-mask for a {}-d signal", m.dim(), x.dim());
  return m.expand_as(x);
}

VideoTokenizer::VideoTokenizer(const VideoTokenizerOptions& o) : options_(o) {
  const VideoTokenizerConfig& c = o.config;
  net_channels_ = c.input_channels > 0 ? c.input_channels : o.channels;
  EGOM2P_CHECK(net_channels_ == o.channels || o.channels == 1, UsageError,
               "video tokenizer: input_channels {} needs a 1-channel modality to replicate (it has {})", net_channels_,
               o.channels);
  padded_h_ = (o.height + 15) / 16 * 16;
  padded_w_ = (o.width + 15) / 16 * 16;
  levels_ = c.patch_levels();
  grid_ = c.grid(VideoFormat{o.frames, 8.0, o.height, o.width});
  const int64_t patch = int64_t{1} << levels_;
  const int64_t downs = [&] {
    int64_t d = 0;
    while ((patch << d) < c.spatial_compression) ++d;
    return d;
  }();
  const int64_t bands = net_channels_ << (3 * levels_);  // C * 8^levels
  const int64_t q = static_cast<int64_t>(c.fsq_levels.size());
  if (c.network == "cells") {
    cell_side_ = c.spatial_compression / patch;
    cells_ = register_module("cells", CellCodec(bands * cell_side_ * cell_side_, c.cell_hidden, q));
    fsq_ = register_module("fsq", FsqQuantizer(c.fsq_levels));
    return;
  }

  // Encoder: conv_in, per level res blocks (+ attention), spatial downs on the first `downs` levels, mid, out.
  enc_in_ = register_module("enc_in", FactorizedConv3d(bands, c.channels));
  encoder_ = register_module("encoder", torch::nn::Sequential());
  int64_t width = c.channels, side = padded_h_ / patch;
  for (size_t i = 0; i < c.channel_mult.size(); ++i) {
    width = add_level(encoder_, c, c.encoder_blocks, width, c.channels * c.channel_mult[i], side);
    if (static_cast<int64_t>(i) < downs) {
      encoder_->push_back(SpatialDownsample(width));
      side /= 2;
    }
  }
  add_mid_block(encoder_, width);
  enc_norm_ = register_module("enc_norm", FrameNorm(width));
  enc_out_ = register_module("enc_out", FactorizedConv3d(width, c.z_channels));
  quant_conv_ = register_module("quant_conv", torch::nn::Linear(c.z_channels, q));
  fsq_ = register_module("fsq", FsqQuantizer(c.fsq_levels));

  // Decoder mirrors it: up-sampling on the last `downs` levels walked in reverse (except level 0).
  post_quant_conv_ = register_module("post_quant_conv", torch::nn::Linear(q, c.z_channels));
  dec_in_ = register_module("dec_in", FactorizedConv3d(c.z_channels, width));
  decoder_ = register_module("decoder", torch::nn::Sequential());
  add_mid_block(decoder_, width);
  const int64_t levels = static_cast<int64_t>(c.channel_mult.size());
  for (int64_t i = levels - 1; i >= 0; --i) {
    width = add_level(decoder_, c, c.decoder_blocks, width, c.channels * c.channel_mult[static_cast<size_t>(i)], side);
    if (i != 0 && levels - 1 - i < downs) {
      decoder_->push_back(SpatialUpsample(width));
      side *= 2;
    }
  }
  dec_norm_ = register_module("dec_norm", FrameNorm(width));
  dec_out_ = register_module("dec_out", FactorizedConv3d(width, bands));
}

at::Tensor VideoTokenizer::latents(const at::Tensor& x, const at::Tensor& mask) {
  const VideoTokenizerOptions& o = options_;
  EGOM2P_CHECK(
      x.dim() == 5 && x.size(1) == o.frames && x.size(2) == o.channels && x.size(3) == o.height && x.size(4) == o.width,
      DataError, "video tokenizer: expected [B, {}, {}, {}, {}] input", o.frames, o.channels, o.height, o.width);
  at::Tensor in = x;
  if (mask.defined()) in = torch::where(video_mask(mask, x), x, torch::zeros_like(x));
  in = in.permute({0, 2, 1, 3, 4});  // [B, C, T, H, W]
  if (net_channels_ != o.channels) in = in.expand({-1, net_channels_, -1, -1, -1});
  if (padded_h_ != o.height || padded_w_ != o.width)
    in = F::pad(in, F::PadFuncOptions({0, padded_w_ - o.width, 0, padded_h_ - o.height, 0, 0}).mode(torch::kReplicate));
  const at::Tensor bands = haar_patch(in.contiguous(), levels_);
  if (cells_) return cells_->encode(bands_to_cells(bands, cell_side_));
  at::Tensor h = enc_in_(to_channels_last_video(bands));
  h = encoder_->forward(h);
  return quant_conv_(enc_out_(F::silu(enc_norm_(h))));  // [B, t, h, w, q]
}

at::Tensor VideoTokenizer::reconstruct(const at::Tensor& codes) {
  const VideoTokenizerOptions& o = options_;
  at::Tensor bands;
  if (cells_) {
    bands = cells_to_bands(cells_->decode(codes).to(at::kFloat), cell_side_);
  } else {
    const at::Tensor h = decoder_->forward(dec_in_(post_quant_conv_(codes)));
    // fp32 from here (a no-op outside autocast): the losses and metrics compare it with the input.
    bands = from_channels_last_video(dec_out_(F::silu(dec_norm_(h))).to(at::kFloat));
  }
  at::Tensor h = haar_unpatch(bands.contiguous(), levels_);  // [B, net C, 4t - 3, H', W']
  h = h.narrow(2, 0, o.frames).narrow(3, 0, o.height).narrow(4, 0, o.width);
  if (net_channels_ != o.channels) h = h.mean(1, /*keepdim=*/true);
  return h.permute({0, 2, 1, 3, 4});  // [B, T, C, H, W]
}

VideoTokenizer::Forward VideoTokenizer::forward(const at::Tensor& x, const at::Tensor& mask) {
  const FsqQuantizerImpl::Output q = fsq_->forward(latents(x, mask));
  return {reconstruct(q.codes), q.indices};
}

at::Tensor VideoTokenizer::encode(const at::Tensor& x, const at::Tensor& mask) {
  at::Tensor z;
  {  // The tokenizer's own precision, whatever the caller's autocast state: the same clip gets
     // the same tokens in tokenize, eval and predict.
    AutocastScope autocast(options_.config.encode_precision == "bf16");
    z = latents(x, mask);
  }
  return fsq_->forward(z.to(at::kFloat)).indices.flatten(1);
}

at::Tensor VideoTokenizer::decode(const at::Tensor& tokens) {
  const int64_t n = grid_[0] * grid_[1] * grid_[2];
  EGOM2P_CHECK(tokens.dim() == 2 && tokens.size(1) == n, DataError, "video tokenizer: expected [B, {}] tokens", n);
  const at::Tensor codes = fsq_->codes_of(tokens.view({tokens.size(0), grid_[0], grid_[1], grid_[2]}));
  AutocastScope autocast(options_.config.decode_precision == "bf16");
  return reconstruct(codes).to(at::kFloat);
}

at::Tensor VideoTokenizer::code_vectors() {
  torch::NoGradGuard no_grad;
  const c10::Device device = fsq_->buffers().front().device();
  return fsq_->codes_of(torch::arange(fsq_->codebook_size(), torch::TensorOptions(torch::kLong).device(device))).cpu();
}

TokenizerLoss VideoTokenizer::loss(const at::Tensor& x, const at::Tensor& mask) {
  const Forward f = forward(x, mask);
  return video_reconstruction_loss(options_.config, x, mask, f.reconstruction, f.indices, codebook_size(),
                                   perceptual_.get(), is_training());
}

TokenizerLoss video_reconstruction_loss(const VideoTokenizerConfig& c, const at::Tensor& x, const at::Tensor& mask,
                                        const at::Tensor& reconstruction, const at::Tensor& indices,
                                        int64_t codebook_size, FeatureNetwork* perceptual, bool training) {
  // Invalid pixels (depth holes) count nowhere: the reconstruction takes the target's value there.
  const at::Tensor valid = mask.defined() ? video_mask(mask, x) : at::Tensor();
  const at::Tensor target = valid.defined() ? torch::where(valid, x, torch::zeros_like(x)) : x;
  const at::Tensor rec = valid.defined() ? torch::where(valid, reconstruction, target) : reconstruction;
  // While training, the valid count of the whole data-parallel batch (this rank's share of it).
  const auto valid_count = [&] { return training ? data_parallel_count(valid.sum()) : valid.sum(); };
  const double count =
      valid.defined() ? std::max<double>(1.0, valid_count().item<double>()) : static_cast<double>(x.numel());
  const at::Tensor l1 = (rec - target).abs().sum() / count;
  at::Tensor total = c.l1_weight * l1;
  TokenizerLoss l;
  l.reconstruction = l1.detach();
  const int64_t b = x.size(0), t = x.size(1);
  const at::Tensor rec_frames = rec.reshape({b * t, x.size(2), x.size(3), x.size(4)});
  const at::Tensor target_frames = target.reshape({b * t, x.size(2), x.size(3), x.size(4)});
  if (c.ssim_weight > 0) {
    const at::Tensor s = ssim(rec_frames, target_frames, 2.0).mean();
    total = total + c.ssim_weight * (1 - s);
    l.stats["ssim"] = s.item<double>();
  }
  if (c.gradient_weight > 0) {
    auto grad_l1 = [&](int64_t dim) {
      const int64_t n = rec_frames.size(dim);
      const at::Tensor dr = rec_frames.narrow(dim, 1, n - 1) - rec_frames.narrow(dim, 0, n - 1);
      const at::Tensor dt = target_frames.narrow(dim, 1, n - 1) - target_frames.narrow(dim, 0, n - 1);
      return (dr - dt).abs().mean();
    };
    const at::Tensor g = grad_l1(2) + grad_l1(3);
    total = total + c.gradient_weight * g;
    l.stats["gradient"] = g.item<double>();
  }
  if (perceptual && c.perceptual_weight > 0) {
    const at::Tensor r3 = rec_frames.size(1) == 3 ? rec_frames : rec_frames.expand({-1, 3, -1, -1});
    const at::Tensor t3 = target_frames.size(1) == 3 ? target_frames : target_frames.expand({-1, 3, -1, -1});
    const at::Tensor p = F::mse_loss(perceptual->features(r3), perceptual->features(t3).detach());
    total = total + c.perceptual_weight * p;
    l.stats["perceptual"] = p.item<double>();
  }
  l.total = total;
  const at::Tensor used = std::get<0>(at::_unique(indices));
  l.stats["usage"] = static_cast<double>(used.numel()) / static_cast<double>(codebook_size);
  return l;
}

}  // namespace egom2p::models
