#include "models/transformer_layers.h"

#include "framework/runtime/error.h"

#include <torch/torch.h>

namespace egom2p::models {
namespace {
torch::nn::Linear linear(int64_t in, int64_t out, bool bias) {
  return torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(bias));
}
}  // namespace

Fp32LayerNormImpl::Fp32LayerNormImpl(const Fp32LayerNormOptions& options_) : options(options_) { reset(); }

void Fp32LayerNormImpl::reset() {
  weight_ = register_parameter("weight", torch::ones({options.dim()}));
  if (options.bias()) bias_ = register_parameter("bias", torch::zeros({options.dim()}));
}

at::Tensor Fp32LayerNormImpl::forward(const at::Tensor& x) {
  // fp32 even under autocast (which does not cover layer_norm in LibTorch 1.13: bf16 input with
  // an fp32 weight raises), and bf16 layer_norm is ~10x slower on this build anyway.
  return at::layer_norm(x.to(at::kFloat), {x.size(-1)}, weight_, bias_, options.eps());
}

AttentionImpl::AttentionImpl(const AttentionOptions& options_) : options(options_) { reset(); }

void AttentionImpl::reset() {
  const int64_t dim = options.dim();
  EGOM2P_CHECK(dim % options.heads() == 0, UsageError, "attention: dim {} is not a multiple of heads {}", dim,
               options.heads());
  if (options.cross()) {
    q_ = register_module("q", linear(dim, dim, options.bias()));
    kv_ = register_module("kv", linear(dim, 2 * dim, options.bias()));
  } else {
    qkv_ = register_module("qkv", linear(dim, 3 * dim, options.bias()));
  }
  proj_ = register_module("proj", linear(dim, dim, options.bias()));
}

at::Tensor AttentionImpl::forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& mask) {
  const int64_t b = x.size(0), nq = x.size(1), d = x.size(2), heads = options.heads(), dh = d / heads;
  at::Tensor q, k, v;
  if (options.cross()) {
    q = q_(x).view({b, nq, heads, dh}).transpose(1, 2);
    auto kv = kv_(context).view({b, context.size(1), 2, heads, dh}).permute({2, 0, 3, 1, 4});
    k = kv[0], v = kv[1];
  } else {
    auto qkv = qkv_(x).view({b, nq, 3, heads, dh}).permute({2, 0, 3, 1, 4});
    q = qkv[0], k = qkv[1], v = qkv[2];
  }
  return proj_(scaled_dot_product_attention(q, k, v, mask).transpose(1, 2).reshape({b, nq, d}));
}

at::Tensor AttentionImpl::query_weight() const {
  return options.cross() ? q_->weight : qkv_->weight.narrow(0, 0, options.dim());
}

at::Tensor AttentionImpl::key_weight() const {
  const int64_t dim = options.dim();
  return options.cross() ? kv_->weight.narrow(0, 0, dim) : qkv_->weight.narrow(0, dim, dim);
}

void AttentionImpl::copy_queries_to_keys() {
  torch::NoGradGuard no_grad;
  key_weight().copy_(query_weight());  // biases, where there are any, start at 0 in both
}

int64_t FeedForwardImpl::hidden_size(int64_t dim, double ratio, const std::string& kind) {
  return kind == "swiglu" ? static_cast<int64_t>(2.0 * ratio * static_cast<double>(dim) / 3.0)
                          : static_cast<int64_t>(ratio * static_cast<double>(dim));
}

FeedForwardImpl::FeedForwardImpl(const FeedForwardOptions& options_) : options(options_) { reset(); }

void FeedForwardImpl::reset() {
  const std::string& kind = options.kind();
  EGOM2P_CHECK(kind == "swiglu" || kind == "gelu", UsageError, "mlp kind '{}': expected swiglu or gelu", kind);
  const int64_t dim = options.dim(), h = hidden_size(dim, options.ratio(), kind);
  if (kind == "swiglu") {
    w1_ = register_module("w1", linear(dim, h, false));
    w2_ = register_module("w2", linear(dim, h, false));
    w3_ = register_module("w3", linear(h, dim, false));
  } else {
    w1_ = register_module("fc1", linear(dim, h, options.bias()));
    w3_ = register_module("fc2", linear(h, dim, options.bias()));
  }
}

at::Tensor FeedForwardImpl::forward(const at::Tensor& x) {
  if (w2_) return w3_(at::silu(w1_(x)) * w2_(x));
  return w3_(at::gelu(w1_(x)));
}

namespace {
// A residual branch's output in fp32 (the residual stream stays fp32), through dropout while
// training. p = 0 skips the call, so the default draws no random numbers.
at::Tensor residual_branch(const at::Tensor& t, double p, bool training) {
  const at::Tensor f = t.to(at::kFloat);
  return p > 0 && training ? at::dropout(f, p, true) : f;
}

Fp32LayerNorm block_norm(const BlockOptions& o) {
  return Fp32LayerNorm(Fp32LayerNormOptions(o.dim()).bias(o.norm_bias()));
}

Attention block_attention(const BlockOptions& o, bool cross) {
  return Attention(AttentionOptions(o.dim(), o.heads()).bias(o.bias()).cross(cross));
}

FeedForward block_mlp(const BlockOptions& o) {
  return FeedForward(FeedForwardOptions(o.dim()).ratio(o.mlp_ratio()).kind(o.mlp()).bias(o.bias()));
}
}  // namespace

EncoderBlockImpl::EncoderBlockImpl(const BlockOptions& options_) : options(options_) { reset(); }

void EncoderBlockImpl::reset() {
  norm1_ = register_module("norm1", block_norm(options));
  attn_ = register_module("attn", block_attention(options, false));
  norm2_ = register_module("norm2", block_norm(options));
  mlp_ = register_module("mlp", block_mlp(options));
}

at::Tensor EncoderBlockImpl::branch(const at::Tensor& t) {
  return residual_branch(t, options.dropout(), is_training());
}

at::Tensor EncoderBlockImpl::forward(const at::Tensor& x, const AttentionMask& self_mask) {
  const at::Tensor h = norm1_(x);
  at::Tensor y = x + branch(attn_(h, h, self_mask));
  return y + branch(mlp_(norm2_(y)));
}

DecoderBlockImpl::DecoderBlockImpl(const BlockOptions& options_) : options(options_) { reset(); }

void DecoderBlockImpl::reset() {
  norm1_ = register_module("norm1", block_norm(options));
  self_attn_ = register_module("self_attn", block_attention(options, false));
  query_norm_ = register_module("query_norm", block_norm(options));
  context_norm_ = register_module("context_norm", block_norm(options));
  cross_attn_ = register_module("cross_attn", block_attention(options, true));
  norm2_ = register_module("norm2", block_norm(options));
  mlp_ = register_module("mlp", block_mlp(options));
}

at::Tensor DecoderBlockImpl::forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& self_mask,
                                     const AttentionMask& cross_mask) {
  const at::Tensor h = norm1_(x);
  at::Tensor y = x + branch(self_attn_(h, h, self_mask));
  y = y + branch(cross_attn_(query_norm_(y), context_norm_(context), cross_mask));
  return y + branch(mlp_(norm2_(y)));
}

at::Tensor DecoderBlockImpl::branch(const at::Tensor& t) {
  return residual_branch(t, options.dropout(), is_training());
}

}  // namespace egom2p::models
