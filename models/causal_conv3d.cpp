#include "models/causal_conv3d.h"

#include "framework/runtime/error.h"
#include "models/attention.h"

#include <torch/torch.h>

#include <cmath>

namespace egom2p::models {
namespace F = torch::nn::functional;

at::Tensor to_channels_last_video(const at::Tensor& x) { return x.permute({0, 2, 3, 4, 1}).contiguous(); }
at::Tensor from_channels_last_video(const at::Tensor& x) { return x.permute({0, 4, 1, 2, 3}).contiguous(); }

FrameConvImpl::FrameConvImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride, bool pad) {
  conv_ = register_module(
      "conv",
      torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).stride(stride).padding(pad ? kernel / 2 : 0)));
}

at::Tensor FrameConvImpl::forward(const at::Tensor& x) {
  const int64_t b = x.size(0), t = x.size(1);
  // [B*T, H, W, C] permuted to NCHW is exactly a channels-last tensor: no copy.
  const at::Tensor frames = x.reshape({b * t, x.size(2), x.size(3), x.size(4)}).permute({0, 3, 1, 2});
  const at::Tensor y = conv_(frames).permute({0, 2, 3, 1}).contiguous();
  return y.view({b, t, y.size(1), y.size(2), y.size(3)});
}

CausalTimeConvImpl::CausalTimeConvImpl(int64_t in, int64_t out, int64_t kernel) : kernel_(kernel) {
  // Conv3d's default initialization (kaiming uniform, a = sqrt 5): bound 1 / sqrt(fan_in).
  const double bound = 1.0 / std::sqrt(static_cast<double>(in * kernel));
  weight_ = register_parameter("weight", torch::empty({kernel, in, out}).uniform_(-bound, bound));
  bias_ = register_parameter("bias", torch::empty({out}).uniform_(-bound, bound));
}

void CausalTimeConvImpl::zero_() {
  torch::NoGradGuard no_grad;
  weight_.zero_();
  bias_.zero_();
}

at::Tensor CausalTimeConvImpl::forward(const at::Tensor& x) {
  const int64_t t = x.size(1);
  const at::Tensor padded = torch::cat({x.narrow(1, 0, 1).expand({-1, kernel_ - 1, -1, -1, -1}), x}, 1);
  // The kernel's frames side by side on the channel axis, then one matmul (2.5x faster fwd + bwd
  // than a matmul per tap).
  std::vector<at::Tensor> taps;
  for (int64_t k = 0; k < kernel_; ++k) taps.push_back(padded.narrow(1, k, t));
  return torch::cat(taps, -1).matmul(weight_.reshape({-1, weight_.size(2)})) + bias_;
}

FactorizedConv3dImpl::FactorizedConv3dImpl(int64_t in, int64_t out) {
  spatial_ = register_module("spatial", FrameConv(in, out));
  temporal_ = register_module("temporal", CausalTimeConv(out, out));
}

at::Tensor FactorizedConv3dImpl::forward(const at::Tensor& x) { return temporal_(spatial_(x)); }

FrameNormImpl::FrameNormImpl(int64_t channels) {
  weight_ = register_parameter("weight", torch::ones({channels}));
  bias_ = register_parameter("bias", torch::zeros({channels}));
}

at::Tensor FrameNormImpl::forward(const at::Tensor& x) {
  // One mean and variance per frame: GroupNorm(1) of the frames as a channels-last batch (the
  // native kernel; 10x faster fwd + bwd than composing it from elementwise ops). In fp32 also
  // under bf16 autocast, where the convolutions hand it bf16: norms stay fp32 (bf16 elementwise
  // kernels are slow in this LibTorch, and group_norm refuses fp32 weights for bf16 input).
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
  const at::Tensor frames = x.to(at::kFloat).reshape({b * t, h, w, c}).permute({0, 3, 1, 2});
  return at::group_norm(frames, 1, weight_, bias_, 1e-6).permute({0, 2, 3, 1}).contiguous().view({b, t, h, w, c});
}

CausalResBlockImpl::CausalResBlockImpl(int64_t in, int64_t out) {
  norm1_ = register_module("norm1", FrameNorm(in));
  conv1_ = register_module("conv1", FactorizedConv3d(in, out));
  norm2_ = register_module("norm2", FrameNorm(out));
  conv2_ = register_module("conv2", FactorizedConv3d(out, out));
  conv2_->zero_output();
  if (in != out) shortcut_ = register_module("shortcut", torch::nn::Linear(in, out));
}

at::Tensor CausalResBlockImpl::forward(const at::Tensor& x) {
  at::Tensor h = conv1_(F::silu(norm1_(x)));
  h = conv2_(F::silu(norm2_(h)));
  return (shortcut_ ? shortcut_(x) : x) + h;
}

SpatialDownsampleImpl::SpatialDownsampleImpl(int64_t channels) {
  conv_ = register_module("conv", FrameConv(channels, channels, 3, 2, /*pad=*/false));
  mix_ = register_module("mix", torch::nn::Linear(channels, channels));
}

at::Tensor SpatialDownsampleImpl::forward(const at::Tensor& x) {
  const at::Tensor padded = F::pad(x, F::PadFuncOptions({0, 0, 0, 1, 0, 1}));  // W and H, at the end
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
  // 2x2 average pool of the unpadded frame (the padding only feeds the conv's last column/row).
  const at::Tensor pooled = x.view({b, t, h / 2, 2, w / 2, 2, c}).mean({3, 5});
  return mix_(conv_(padded) + pooled);
}

SpatialUpsampleImpl::SpatialUpsampleImpl(int64_t channels) {
  conv_ = register_module("conv", FrameConv(channels, channels));
  mix_ = register_module("mix", torch::nn::Linear(channels, channels));
}

at::Tensor SpatialUpsampleImpl::forward(const at::Tensor& x) {
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
  const at::Tensor up = x.unsqueeze(3).unsqueeze(5).expand({b, t, h, 2, w, 2, c}).reshape({b, t, 2 * h, 2 * w, c});
  const at::Tensor y = up + conv_(up);
  return y + mix_(y);
}

VideoAttentionImpl::VideoAttentionImpl(int64_t channels, bool temporal) : temporal_(temporal) {
  norm_ = register_module("norm", FrameNorm(channels));
  qkv_ = register_module("qkv", torch::nn::Linear(channels, 3 * channels));
  proj_ = register_module("proj", torch::nn::Linear(channels, channels));
  torch::NoGradGuard no_grad;
  proj_->weight.zero_();
  proj_->bias.zero_();
}

at::Tensor VideoAttentionImpl::forward(const at::Tensor& x) {
  // The fused projection laid out as sequences, then split: the layout its checkpoints trained with.
  const auto qkv = video_sequences(qkv_(norm_(x)), temporal_).chunk(3, -1);
  const at::Tensor out = scaled_dot_product_attention(
      qkv[0], qkv[1], qkv[2], video_attention_mask(x.size(1), temporal_), ScoreScaling::kBeforeFp32Cast);
  return x + proj_(video_from_sequences(out, x.sizes(), temporal_));
}

}  // namespace egom2p::models
