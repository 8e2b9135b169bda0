#pragma once
// Causal 3D building blocks of the discrete video tokenizer (design.md §5.2, after the Cosmos
// tokenizer's layers3d): convolutions that never look at future frames (the past is padded
// with copies of frame 0), factorized into a spatial (1,3,3) and a temporal (3,1,1) part,
// per-frame GroupNorm, residual blocks, spatial down/up-sampling, and attention over the pixels
// of a frame and (causally) over the frames of a pixel.
//
// Layout: activations are channels-last video [B, T, H, W, C]. The spatial convolutions then
// run as channels-last conv2d over B*T frames and the temporal ones as matmuls over C: measured
// here 6.5x (spatial) and ~4x (temporal) faster than Conv3d on [B, C, T, H, W], fwd + bwd.

#include <torch/nn/module.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

namespace egom2p::models {

/// [B, C, T, H, W] <-> [B, T, H, W, C] (contiguous copies).
at::Tensor to_channels_last_video(const at::Tensor& x);
at::Tensor from_channels_last_video(const at::Tensor& x);

/// The (1, k, k) part: a conv2d on every frame; zero padding k / 2 unless `pad` is false.
class FrameConvImpl : public torch::nn::Module {
 public:
  FrameConvImpl(int64_t in, int64_t out, int64_t kernel = 3, int64_t stride = 1, bool pad = true);
  at::Tensor forward(const at::Tensor& x);  // [B, T, H, W, C]

 private:
  torch::nn::Conv2d conv_{nullptr};
};
TORCH_MODULE(FrameConv);

/// The (k, 1, 1) part, causal: frame t sees frames t - k + 1 .. t, frame 0 repeated before the start.
class CausalTimeConvImpl : public torch::nn::Module {
 public:
  CausalTimeConvImpl(int64_t in, int64_t out, int64_t kernel = 3);
  at::Tensor forward(const at::Tensor& x);  // [B, T, H, W, C]
  void zero_();                             // weight and bias to zero

 private:
  int64_t kernel_;
  at::Tensor weight_;  // [kernel, in, out]; tap k multiplies frame t - (kernel - 1) + k
  at::Tensor bias_;    // [out]
};
TORCH_MODULE(CausalTimeConv);

/// A 3x3x3 causal convolution factorized as (1,3,3) then (3,1,1).
class FactorizedConv3dImpl : public torch::nn::Module {
 public:
  FactorizedConv3dImpl(int64_t in, int64_t out);
  at::Tensor forward(const at::Tensor& x);
  /// The output starts at zero: the temporal part's weights are zeroed.
  void zero_output() { temporal_->zero_(); }

 private:
  FrameConv spatial_{nullptr};
  CausalTimeConv temporal_{nullptr};
};
TORCH_MODULE(FactorizedConv3d);

/// GroupNorm(1 group, eps 1e-6) over each frame separately (no statistic crosses time).
class FrameNormImpl : public torch::nn::Module {
 public:
  explicit FrameNormImpl(int64_t channels);
  at::Tensor forward(const at::Tensor& x);

 private:
  at::Tensor weight_, bias_;
};
TORCH_MODULE(FrameNorm);

/// norm-SiLU-conv-norm-SiLU-conv plus the input (through a 1x1x1 conv when channels change).
/// The branch's last layer starts at zero, so every block starts as the identity (measured:
/// a small tokenizer's error after 300 steps 0.22 -> 0.095 against the default init).
class CausalResBlockImpl : public torch::nn::Module {
 public:
  CausalResBlockImpl(int64_t in, int64_t out);
  at::Tensor forward(const at::Tensor& x);

 private:
  FrameNorm norm1_{nullptr}, norm2_{nullptr};
  FactorizedConv3d conv1_{nullptr}, conv2_{nullptr};
  torch::nn::Linear shortcut_{nullptr};
};
TORCH_MODULE(CausalResBlock);

/// Halves H and W: a stride-2 (1,3,3) conv of the bottom/right zero-padded input plus a 2x2
/// average pool, then a 1x1x1 conv.
class SpatialDownsampleImpl : public torch::nn::Module {
 public:
  explicit SpatialDownsampleImpl(int64_t channels);
  at::Tensor forward(const at::Tensor& x);

 private:
  FrameConv conv_{nullptr};
  torch::nn::Linear mix_{nullptr};
};
TORCH_MODULE(SpatialDownsample);

/// Doubles H and W: nearest-neighbour repeat plus a (1,3,3) conv of it, then a residual 1x1x1 conv.
class SpatialUpsampleImpl : public torch::nn::Module {
 public:
  explicit SpatialUpsampleImpl(int64_t channels);
  at::Tensor forward(const at::Tensor& x);

 private:
  FrameConv conv_{nullptr};
  torch::nn::Linear mix_{nullptr};
};
TORCH_MODULE(SpatialUpsample);

/// Single-head self-attention with a residual (attend_within_video, models/attention.h): over
/// the H*W pixels of each frame (`temporal` false), or over the T frames of each pixel, causally
/// (`temporal` true); one fused `qkv` projection. The output projection starts at zero (the
/// block starts as the identity).
class VideoAttentionImpl : public torch::nn::Module {
 public:
  VideoAttentionImpl(int64_t channels, bool temporal);
  at::Tensor forward(const at::Tensor& x);

 private:
  bool temporal_;
  FrameNorm norm_{nullptr};
  torch::nn::Linear qkv_{nullptr}, proj_{nullptr};
};
TORCH_MODULE(VideoAttention);

}  // namespace egom2p::models
