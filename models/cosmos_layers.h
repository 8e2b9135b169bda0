#pragma once
// The layers of NVIDIA's Cosmos DV video tokenizer (the official cosmos_tokenizer/modules/
// layers3d.py, factorized variant), with its parameter names and shapes, so that the released
// encoder.jit / decoder.jit tensors load key for key: a causal conv is `conv3d.weight` [out, in,
// kt, kh, kw], a norm `norm.weight`, a res block `norm1, conv1.{0,1}, norm2, conv2.{0,1},
// nin_shortcut`, attention `norm, q, k, v, proj_out`, the hybrid down / up-samplers `conv1..3`.
//
// Activations are channels-last video [B, T, H, W, C]: a (1, k, k) convolution is a channels-last
// conv2d over the B*T frames and a (k, 1, 1) one a conv2d over [B, C, T, H*W], both the oneDNN
// kernels, with the Cosmos causal padding (the first frame repeated before the clip).

#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

namespace egom2p::models {

/// Cosmos' CausalConv3d for the kernels the factorized network has: (1, k, k) with spatial
/// stride and zero padding, (k, 1, 1) with time stride (the first frame repeated k - stride times
/// before the clip), and (1, 1, 1).
struct CosmosConvOptions {
  CosmosConvOptions(int64_t in, int64_t out) : in_(in), out_(out) {}
  TORCH_ARG(int64_t, in);
  TORCH_ARG(int64_t, out);
  TORCH_ARG(int64_t, time_kernel) = 1;
  TORCH_ARG(int64_t, space_kernel) = 1;
  TORCH_ARG(int64_t, stride) = 1;  // spatial
  TORCH_ARG(int64_t, time_stride) = 1;
  TORCH_ARG(int64_t, padding) = 0;  // spatial, zeros
};

class CosmosConvImpl : public torch::nn::Cloneable<CosmosConvImpl> {
 public:
  explicit CosmosConvImpl(const CosmosConvOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x);  // [B, T, H, W, C]
  CosmosConvOptions options;

 private:
  torch::nn::Conv3d conv3d_{nullptr};  // the parameters only (its forward is not used)
};
TORCH_MODULE(CosmosConv);

/// A (1,3,3) conv (zero padding 1) then a causal (3,1,1) conv, as torch.nn.Sequential (keys
/// `0.` and `1.`).
torch::nn::Sequential cosmos_factorized_conv(int64_t in, int64_t out);

/// Cosmos' CausalNormalize with one group: GroupNorm(1, C, eps 1e-6) of each frame.
class CosmosNormImpl : public torch::nn::Module {
 public:
  explicit CosmosNormImpl(int64_t channels);
  at::Tensor forward(const at::Tensor& x);

 private:
  torch::nn::GroupNorm norm_{nullptr};
};
TORCH_MODULE(CosmosNorm);

/// CausalResnetBlockFactorized3d: x + conv2(silu(norm2(conv1(silu(norm1(x)))))), the input
/// through a 1x1x1 conv when the width changes.
class CosmosResBlockImpl : public torch::nn::Module {
 public:
  CosmosResBlockImpl(int64_t in, int64_t out);
  at::Tensor forward(const at::Tensor& x);

 private:
  CosmosNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::Sequential conv1_{nullptr}, conv2_{nullptr};
  CosmosConv nin_shortcut_{nullptr};
};
TORCH_MODULE(CosmosResBlock);

/// CausalAttnBlock (over the pixels of each frame) or CausalTemporalAttnBlock (over the frames
/// of each pixel, causally): single head, 1x1x1 q / k / v / proj_out convs, residual; the
/// attention itself is attend_within_video (models/attention.h).
class CosmosAttentionImpl : public torch::nn::Module {
 public:
  CosmosAttentionImpl(int64_t channels, bool temporal);
  at::Tensor forward(const at::Tensor& x);

 private:
  bool temporal_;
  CosmosNorm norm_{nullptr};
  CosmosConv q_{nullptr}, k_{nullptr}, v_{nullptr}, proj_out_{nullptr};
};
TORCH_MODULE(CosmosAttention);

/// Spatial then causal temporal attention, as torch.nn.Sequential (keys `0.` and `1.`).
torch::nn::Sequential cosmos_attention_pair(int64_t channels);

/// CausalHybridDownsample3d: a stride-2 (1,3,3) conv plus a 2x2 average pool, a time-stride-2
/// (3,1,1) conv plus a 2-frame average pool, then a 1x1x1 conv; the identity when neither is on.
class CosmosDownsampleImpl : public torch::nn::Module {
 public:
  CosmosDownsampleImpl(int64_t channels, bool spatial, bool temporal);
  at::Tensor forward(const at::Tensor& x);

 private:
  bool spatial_, temporal_;
  CosmosConv conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
};
TORCH_MODULE(CosmosDownsample);

/// CausalHybridUpsample3d: frames repeated (the first once) plus a (3,1,1) conv of them, pixels
/// repeated 2x2 plus a (1,3,3) conv of them, then a 1x1x1 conv; the identity when neither is on.
class CosmosUpsampleImpl : public torch::nn::Module {
 public:
  CosmosUpsampleImpl(int64_t channels, bool spatial, bool temporal);
  at::Tensor forward(const at::Tensor& x);

 private:
  bool spatial_, temporal_;
  CosmosConv conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
};
TORCH_MODULE(CosmosUpsample);

}  // namespace egom2p::models
