#pragma once
// The blocks of the EgoM2P encoder-decoder (design.md §8): pre-norm attention and MLP blocks with
// LayerNorm (eps 1e-6, bias optional), multi-head attention taking an additive mask, SwiGLU (no
// biases, hidden int(2 * 4D / 3)) or GELU MLPs. Norms and softmax run in fp32 even under bf16
// autocast (this CPU's bf16 elementwise kernels are slow, design.md §12); matmuls follow autocast.

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/linear.h>

#include <string>

namespace egom2p::models {

/// LayerNorm with a weight and, optionally, a bias (EgoM2P's SwiGLU models have none, its GELU
/// models one), computed in fp32; returns fp32.
class Fp32LayerNormImpl : public torch::nn::Module {
 public:
  explicit Fp32LayerNormImpl(int64_t dim, double eps = 1e-6, bool bias = false);
  at::Tensor forward(const at::Tensor& x);

 private:
  at::Tensor weight_, bias_;
  double eps_;
};
TORCH_MODULE(Fp32LayerNorm);

/// Which keys each query may attend to, as the attention uses it: `bias` [B, Nq, Nk] is 0 where
/// allowed and -inf elsewhere, except in rows with nothing allowed, which are 0 and switched off
/// by `keep` [B, Nq, 1] (1 / 0): such a query attends to nothing, and neither its softmax nor its
/// gradient ever sees a NaN (an all -inf softmax row is NaN, and so is its backward). Both are
/// undefined when every key is allowed everywhere (no masking work at all).
struct AttentionMask {
  at::Tensor bias, keep;
};
AttentionMask attention_mask(const at::Tensor& allowed);

/// Multi-head attention: queries from x, keys/values from `context` (x itself for
/// self-attention), masked by `mask` (attention_mask).
class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t heads, bool bias, bool cross);
  at::Tensor forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& mask);
  /// Mimetic init (model.attention_init): the key projection becomes a copy of the query
  /// projection, so that W_q^T W_k = W_q^T W_q is positive semi-definite and each query starts out
  /// attending most to the keys that resemble it (the same position, the same code). Training
  /// then moves the two apart freely.
  void copy_queries_to_keys();

 private:
  at::Tensor query_weight() const;  // [dim, dim] views into the projections
  at::Tensor key_weight() const;
  int64_t heads_, dim_;
  bool cross_;
  torch::nn::Linear qkv_{nullptr}, q_{nullptr}, kv_{nullptr}, proj_{nullptr};
};
TORCH_MODULE(Attention);

/// "swiglu": w3(silu(w1 x) * w2 x), no biases, hidden int(2 * ratio * D / 3);
/// "gelu": fc2(gelu(fc1 x)), hidden ratio * D, biases as configured.
class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(int64_t dim, double ratio, const std::string& kind, bool bias);
  at::Tensor forward(const at::Tensor& x);
  static int64_t hidden_size(int64_t dim, double ratio, const std::string& kind);

 private:
  bool swiglu_;
  torch::nn::Linear w1_{nullptr}, w2_{nullptr}, w3_{nullptr};
};
TORCH_MODULE(FeedForward);

struct BlockOptions {
  int64_t dim = 256, heads = 4;
  double mlp_ratio = 4.0;
  std::string mlp = "swiglu";
  bool bias = false;       // attention and GELU-MLP linears
  bool norm_bias = false;  // LayerNorm biases
  double dropout = 0;      // on each residual branch's output, in training only (0: none)
};

/// x += Attn(LN x); x += MLP(LN x) (each branch through dropout while training).
class EncoderBlockImpl : public torch::nn::Module {
 public:
  explicit EncoderBlockImpl(const BlockOptions& o);
  at::Tensor forward(const at::Tensor& x, const AttentionMask& self_mask);
  void mimetic_init() { attn_->copy_queries_to_keys(); }

 private:
  at::Tensor branch(const at::Tensor& t);
  double dropout_;
  Fp32LayerNorm norm1_{nullptr}, norm2_{nullptr};
  Attention attn_{nullptr};
  FeedForward mlp_{nullptr};
};
TORCH_MODULE(EncoderBlock);

/// x += SelfAttn(LN x); x += CrossAttn(LN_q x, LN_c context); x += MLP(LN x) (dropout as above).
class DecoderBlockImpl : public torch::nn::Module {
 public:
  explicit DecoderBlockImpl(const BlockOptions& o);
  at::Tensor forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& self_mask,
                     const AttentionMask& cross_mask);
  void mimetic_init() {
    self_attn_->copy_queries_to_keys();
    cross_attn_->copy_queries_to_keys();
  }

 private:
  at::Tensor branch(const at::Tensor& t);
  double dropout_;
  Fp32LayerNorm norm1_{nullptr}, query_norm_{nullptr}, context_norm_{nullptr}, norm2_{nullptr};
  Attention self_attn_{nullptr}, cross_attn_{nullptr};
  FeedForward mlp_{nullptr};
};
TORCH_MODULE(DecoderBlock);

}  // namespace egom2p::models
