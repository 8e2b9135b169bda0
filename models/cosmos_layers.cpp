#include "models/cosmos_layers.h"

#include "framework/runtime/error.h"
#include "models/attention.h"

#include <torch/torch.h>

namespace egom2p::models {
namespace F = torch::nn::functional;
namespace {

CosmosConv pointwise(int64_t in, int64_t out) { return CosmosConv(CosmosConvOptions(in, out)); }

// The first frame repeated `n` times before the clip (Cosmos' causal padding of time).
at::Tensor repeat_first_frame(const at::Tensor& x, int64_t n) {
  if (n == 0) return x;
  return at::cat({x.narrow(1, 0, 1).expand({-1, n, -1, -1, -1}), x}, 1);
}

}  // namespace

CosmosConvImpl::CosmosConvImpl(const CosmosConvOptions& options_) : options(options_) { reset(); }

void CosmosConvImpl::reset() {
  const CosmosConvOptions& o = options;
  EGOM2P_CHECK(o.time_kernel() == 1 || o.space_kernel() == 1, UsageError,
               "cosmos conv: a ({0},{1},{1}) kernel is not factorized", o.time_kernel(), o.space_kernel());
  EGOM2P_CHECK(o.time_kernel() > 1 || o.time_stride() == 1, UsageError,
               "cosmos conv: time stride without a time kernel");
  EGOM2P_CHECK(o.time_kernel() == 1 || (o.padding() == 0 && o.stride() == 1), UsageError,
               "cosmos conv: a time kernel pads and strides in time only");
  conv3d_ = register_module("conv3d", torch::nn::Conv3d(torch::nn::Conv3dOptions(
                                          o.in(), o.out(), {o.time_kernel(), o.space_kernel(), o.space_kernel()})));
}

at::Tensor CosmosConvImpl::forward(const at::Tensor& x) {
  const at::Tensor& w = conv3d_->weight;
  const at::Tensor& bias = conv3d_->bias;
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), wd = x.size(3), c = x.size(4);
  const CosmosConvOptions& o = options;
  EGOM2P_CHECK(c == o.in(), DataError, "cosmos conv: {} input channels, expected {}", c, o.in());
  if (o.time_kernel() == 1) {
    // [B*T, H, W, C] permuted to NCHW is a channels-last tensor: no copy. 1x1 kernels too go
    // through oneDNN's convolution, measured 2-4x faster here than at::linear in fp32.
    const at::Tensor frames = x.reshape({b * t, h, wd, c}).permute({0, 3, 1, 2});
    const at::Tensor y = at::conv2d(frames, w.squeeze(2), bias, {o.stride(), o.stride()}, {o.padding(), o.padding()})
                             .permute({0, 2, 3, 1})
                             .contiguous();
    return y.view({b, t, y.size(1), y.size(2), y.size(3)});
  }
  // (k, 1, 1): time is the conv2d's height, the pixels its width.
  const at::Tensor padded = repeat_first_frame(x, o.time_kernel() - o.time_stride());
  const at::Tensor seq = padded.reshape({b, padded.size(1), h * wd, c}).permute({0, 3, 1, 2});
  const at::Tensor y = at::conv2d(seq, w.view({o.out(), o.in(), o.time_kernel(), 1}), bias, {o.time_stride(), 1})
                           .permute({0, 2, 3, 1})
                           .contiguous();
  return y.view({b, y.size(1), h, wd, o.out()});
}

torch::nn::Sequential cosmos_factorized_conv(int64_t in, int64_t out) {
  return torch::nn::Sequential(CosmosConv(CosmosConvOptions(in, out).space_kernel(3).padding(1)),
                               CosmosConv(CosmosConvOptions(out, out).time_kernel(3)));
}

CosmosNormImpl::CosmosNormImpl(int64_t channels) {
  norm_ = register_module("norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(1, channels).eps(1e-6)));
}

at::Tensor CosmosNormImpl::forward(const at::Tensor& x) {
  // One mean and variance per frame, in fp32 also under bf16 autocast.
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
  const at::Tensor frames = x.to(at::kFloat).reshape({b * t, h, w, c}).permute({0, 3, 1, 2});
  return at::group_norm(frames, 1, norm_->weight, norm_->bias, 1e-6)
      .permute({0, 2, 3, 1})
      .contiguous()
      .view({b, t, h, w, c});
}

CosmosResBlockImpl::CosmosResBlockImpl(int64_t in, int64_t out) {
  norm1_ = register_module("norm1", CosmosNorm(in));
  conv1_ = register_module("conv1", cosmos_factorized_conv(in, out));
  norm2_ = register_module("norm2", CosmosNorm(out));
  conv2_ = register_module("conv2", cosmos_factorized_conv(out, out));
  if (in != out) nin_shortcut_ = register_module("nin_shortcut", pointwise(in, out));
}

at::Tensor CosmosResBlockImpl::forward(const at::Tensor& x) {
  at::Tensor h = conv1_->forward(F::silu(norm1_(x)));
  h = conv2_->forward(F::silu(norm2_(h)));
  return (nin_shortcut_ ? nin_shortcut_(x) : x) + h;
}

CosmosAttentionImpl::CosmosAttentionImpl(int64_t channels, bool temporal) : temporal_(temporal) {
  norm_ = register_module("norm", CosmosNorm(channels));
  q_ = register_module("q", pointwise(channels, channels));
  k_ = register_module("k", pointwise(channels, channels));
  v_ = register_module("v", pointwise(channels, channels));
  proj_out_ = register_module("proj_out", pointwise(channels, channels));
}

at::Tensor CosmosAttentionImpl::forward(const at::Tensor& x) {
  const at::Tensor n = norm_(x);
  return x + proj_out_(attend_within_video(q_(n), k_(n), v_(n), temporal_));
}

torch::nn::Sequential cosmos_attention_pair(int64_t channels) {
  return torch::nn::Sequential(CosmosAttention(channels, false), CosmosAttention(channels, true));
}

CosmosDownsampleImpl::CosmosDownsampleImpl(int64_t channels, bool spatial, bool temporal)
    : spatial_(spatial), temporal_(temporal) {
  conv1_ = register_module("conv1", CosmosConv(CosmosConvOptions(channels, channels).space_kernel(3).stride(2)));
  conv2_ = register_module("conv2", CosmosConv(CosmosConvOptions(channels, channels).time_kernel(3).time_stride(2)));
  conv3_ = register_module("conv3", pointwise(channels, channels));
}

at::Tensor CosmosDownsampleImpl::forward(const at::Tensor& input) {
  if (!spatial_ && !temporal_) return input;
  at::Tensor x = input;
  if (spatial_) {
    const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
    EGOM2P_CHECK(h % 2 == 0 && w % 2 == 0, DataError, "cosmos downsample: odd frame size {}x{}", w, h);
    const at::Tensor padded = F::pad(x, F::PadFuncOptions({0, 0, 0, 1, 0, 1}));  // W and H, at the end
    x = conv1_(padded) + x.view({b, t, h / 2, 2, w / 2, 2, c}).mean({3, 5});
  }
  if (temporal_) {
    x = repeat_first_frame(x, 1);
    const int64_t pairs = x.size(1) / 2;
    const at::Tensor pooled = x.narrow(1, 0, 2 * pairs).unflatten(1, {pairs, 2}).mean(2);
    x = conv2_(x) + pooled;
  }
  return conv3_(x);
}

CosmosUpsampleImpl::CosmosUpsampleImpl(int64_t channels, bool spatial, bool temporal)
    : spatial_(spatial), temporal_(temporal) {
  conv1_ = register_module("conv1", CosmosConv(CosmosConvOptions(channels, channels).time_kernel(3)));
  conv2_ = register_module("conv2", CosmosConv(CosmosConvOptions(channels, channels).space_kernel(3).padding(1)));
  conv3_ = register_module("conv3", pointwise(channels, channels));
}

at::Tensor CosmosUpsampleImpl::forward(const at::Tensor& input) {
  if (!spatial_ && !temporal_) return input;
  at::Tensor x = input;
  if (temporal_) {
    // Every frame twice, the first once: T -> 2T - 1 (a single frame stays one).
    if (x.size(1) > 1) x = x.repeat_interleave(2, 1).narrow(1, 1, 2 * x.size(1) - 1);
    x = conv1_(x) + x;
  }
  if (spatial_) {
    const int64_t b = x.size(0), t = x.size(1), h = x.size(2), w = x.size(3), c = x.size(4);
    x = x.unsqueeze(3).unsqueeze(5).expand({b, t, h, 2, w, 2, c}).reshape({b, t, 2 * h, 2 * w, c});
    x = conv2_(x) + x;
  }
  return conv3_(x);
}

}  // namespace egom2p::models
