#pragma once
// The blocks of the EgoM2P encoder-decoder (design.md §8): pre-norm attention and MLP blocks with
// LayerNorm (eps 1e-6, bias optional), multi-head attention taking an additive mask, SwiGLU (no
// biases, hidden int(2 * 4D / 3)) or GELU MLPs. Norms and softmax run in fp32 even under bf16
// autocast (this CPU's bf16 elementwise kernels are slow, design.md §12); matmuls follow autocast.

#include "models/attention.h"

#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/modules/linear.h>

#include <string>

namespace egom2p::models {

/// LayerNorm over the last dimension: its width, eps, and whether it has a bias (EgoM2P's SwiGLU
/// models have none, its GELU models one).
struct Fp32LayerNormOptions {
  explicit Fp32LayerNormOptions(int64_t dim) : dim_(dim) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(double, eps) = 1e-6;
  TORCH_ARG(bool, bias) = false;
};

/// LayerNorm with a weight and, optionally, a bias, computed in fp32; returns fp32.
class Fp32LayerNormImpl : public torch::nn::Cloneable<Fp32LayerNormImpl> {
 public:
  explicit Fp32LayerNormImpl(const Fp32LayerNormOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x);
  Fp32LayerNormOptions options;

 private:
  at::Tensor weight_, bias_;
};
TORCH_MODULE(Fp32LayerNorm);

/// Multi-head attention of width `dim`: queries, keys and values from x (one `qkv` projection),
/// or with `cross` queries from x (`q`) and keys and values from a context (`kv`); then `proj`.
struct AttentionOptions {
  AttentionOptions(int64_t dim, int64_t heads) : dim_(dim), heads_(heads) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, heads);
  TORCH_ARG(bool, bias) = false;   // on the projections
  TORCH_ARG(bool, cross) = false;  // keys and values from a context
};

/// The projections around scaled_dot_product_attention (models/attention.h), masked by an
/// AttentionMask.
class AttentionImpl : public torch::nn::Cloneable<AttentionImpl> {
 public:
  explicit AttentionImpl(const AttentionOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& mask);
  /// Mimetic init (model.attention_init): the key projection becomes a copy of the query
  /// projection, so that W_q^T W_k = W_q^T W_q is positive semi-definite and each query starts out
  /// attending most to the keys that resemble it (the same position, the same code). Training
  /// then moves the two apart freely.
  void copy_queries_to_keys();
  AttentionOptions options;

 private:
  at::Tensor query_weight() const;  // [dim, dim] views into the projections
  at::Tensor key_weight() const;
  torch::nn::Linear qkv_{nullptr}, q_{nullptr}, kv_{nullptr}, proj_{nullptr};
};
TORCH_MODULE(Attention);

/// "swiglu": w3(silu(w1 x) * w2 x), no biases, hidden int(2 * ratio * D / 3);
/// "gelu": fc2(gelu(fc1 x)), hidden ratio * D, biases as configured.
struct FeedForwardOptions {
  explicit FeedForwardOptions(int64_t dim) : dim_(dim) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(double, ratio) = 4.0;
  TORCH_ARG(std::string, kind) = "swiglu";
  TORCH_ARG(bool, bias) = false;  // gelu's linears
};

class FeedForwardImpl : public torch::nn::Cloneable<FeedForwardImpl> {
 public:
  explicit FeedForwardImpl(const FeedForwardOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x);
  static int64_t hidden_size(int64_t dim, double ratio, const std::string& kind);
  FeedForwardOptions options;

 private:
  torch::nn::Linear w1_{nullptr}, w2_{nullptr}, w3_{nullptr};
};
TORCH_MODULE(FeedForward);

/// An encoder or decoder block of width `dim`.
struct BlockOptions {
  BlockOptions(int64_t dim, int64_t heads) : dim_(dim), heads_(heads) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, heads);
  TORCH_ARG(double, mlp_ratio) = 4.0;
  TORCH_ARG(std::string, mlp) = "swiglu";
  TORCH_ARG(bool, bias) = false;       // attention and GELU-MLP linears
  TORCH_ARG(bool, norm_bias) = false;  // LayerNorm biases
  TORCH_ARG(double, dropout) = 0;      // on each residual branch's output, in training only (0: none)
};

/// x += Attn(LN x); x += MLP(LN x) (each branch through dropout while training).
class EncoderBlockImpl : public torch::nn::Cloneable<EncoderBlockImpl> {
 public:
  explicit EncoderBlockImpl(const BlockOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x, const AttentionMask& self_mask);
  void mimetic_init() { attn_->copy_queries_to_keys(); }
  BlockOptions options;

 private:
  at::Tensor branch(const at::Tensor& t);
  Fp32LayerNorm norm1_{nullptr}, norm2_{nullptr};
  Attention attn_{nullptr};
  FeedForward mlp_{nullptr};
};
TORCH_MODULE(EncoderBlock);

/// x += SelfAttn(LN x); x += CrossAttn(LN_q x, LN_c context); x += MLP(LN x) (dropout as above).
class DecoderBlockImpl : public torch::nn::Cloneable<DecoderBlockImpl> {
 public:
  explicit DecoderBlockImpl(const BlockOptions& options);
  void reset() override;
  at::Tensor forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& self_mask,
                     const AttentionMask& cross_mask);
  void mimetic_init() {
    self_attn_->copy_queries_to_keys();
    cross_attn_->copy_queries_to_keys();
  }
  BlockOptions options;

 private:
  at::Tensor branch(const at::Tensor& t);
  Fp32LayerNorm norm1_{nullptr}, query_norm_{nullptr}, context_norm_{nullptr}, norm2_{nullptr};
  Attention self_attn_{nullptr}, cross_attn_{nullptr};
  FeedForward mlp_{nullptr};
};
TORCH_MODULE(DecoderBlock);

}  // namespace egom2p::models
