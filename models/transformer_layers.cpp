#include "models/transformer_layers.h"

#include <torch/torch.h>

#include <algorithm>

#include <cmath>
#include <limits>

namespace egom2p::models {
namespace F = torch::nn::functional;

Fp32LayerNormImpl::Fp32LayerNormImpl(int64_t dim, double eps, bool bias) : eps_(eps) {
  weight_ = register_parameter("weight", torch::ones({dim}));
  if (bias) bias_ = register_parameter("bias", torch::zeros({dim}));
}

at::Tensor Fp32LayerNormImpl::forward(const at::Tensor& x) {
  // fp32 even under autocast (which does not cover layer_norm in LibTorch 1.13: bf16 input with
  // an fp32 weight raises), and bf16 layer_norm is ~10x slower on this build anyway.
  return at::layer_norm(x.to(at::kFloat), {x.size(-1)}, weight_, bias_, eps_);
}

AttentionMask attention_mask(const at::Tensor& allowed) {
  if (allowed.numel() > 0 && allowed.all().item<bool>()) return {};  // nothing masked: no [B, Nq, Nk] work
  const at::Tensor any = allowed.any(-1, /*keepdim=*/true);
  const at::Tensor blocked = allowed.logical_not() & any;  // rows with nothing allowed stay 0
  return {at::zeros(allowed.sizes(), at::kFloat).masked_fill_(blocked, -std::numeric_limits<float>::infinity()),
          any.to(at::kFloat)};
}

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads, bool bias, bool cross)
    : heads_(heads), dim_(dim), cross_(cross) {
  TORCH_CHECK(dim % heads == 0, "attention: dim ", dim, " is not a multiple of heads ", heads);
  if (cross) {
    q_ = register_module("q", torch::nn::Linear(torch::nn::LinearOptions(dim, dim).bias(bias)));
    kv_ = register_module("kv", torch::nn::Linear(torch::nn::LinearOptions(dim, 2 * dim).bias(bias)));
  } else {
    qkv_ = register_module("qkv", torch::nn::Linear(torch::nn::LinearOptions(dim, 3 * dim).bias(bias)));
  }
  proj_ = register_module("proj", torch::nn::Linear(torch::nn::LinearOptions(dim, dim).bias(bias)));
}

namespace {
// Without gradients, queries go through the softmax in blocks of at most this many score
// entries (64 MB of fp32): the [B, heads, Nq, Nk] scores of a 5120-token input (1.3 GB a layer
// at base size) are never held at once. Each query's row is computed as a whole, so the result
// is the unblocked one.
constexpr int64_t kInferenceScoreBlock = int64_t{16} << 20;

at::Tensor attend(const at::Tensor& q, const at::Tensor& k, const at::Tensor& v, const AttentionMask& mask,
                  double scale) {
  at::Tensor scores = at::matmul(q, k.transpose(-2, -1)).to(at::kFloat) * scale;
  if (!mask.bias.defined()) return at::matmul(at::softmax(scores, -1).to(v.scalar_type()), v);  // every key allowed
  scores = scores + mask.bias.unsqueeze(1);  // [B, 1, Nq, Nk] over the heads
  const at::Tensor weights = at::softmax(scores, -1) * mask.keep.unsqueeze(1);
  return at::matmul(weights.to(v.scalar_type()), v);
}
}  // namespace

at::Tensor AttentionImpl::forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& mask) {
  const int64_t b = x.size(0), nq = x.size(1), d = x.size(2), dh = d / heads_;
  at::Tensor q, k, v;
  if (cross_) {
    q = q_(x).view({b, nq, heads_, dh}).transpose(1, 2);
    auto kv = kv_(context).view({b, context.size(1), 2, heads_, dh}).permute({2, 0, 3, 1, 4});
    k = kv[0], v = kv[1];
  } else {
    auto qkv = qkv_(x).view({b, nq, 3, heads_, dh}).permute({2, 0, 3, 1, 4});
    q = qkv[0], k = qkv[1], v = qkv[2];
  }
  const double scale = 1.0 / std::sqrt(static_cast<double>(dh));
  const int64_t nk = k.size(2);
  const int64_t rows = std::max<int64_t>(1, kInferenceScoreBlock / std::max<int64_t>(1, b * heads_ * nk));
  if (at::GradMode::is_enabled() || rows >= nq)
    return proj_(attend(q, k, v, mask, scale).transpose(1, 2).reshape({b, nq, d}));
  std::vector<at::Tensor> blocks;
  for (int64_t r = 0; r < nq; r += rows) {
    const int64_t n = std::min(rows, nq - r);
    AttentionMask m;
    if (mask.bias.defined()) m = {mask.bias.narrow(1, r, n), mask.keep.narrow(1, r, n)};
    blocks.push_back(attend(q.narrow(2, r, n), k, v, m, scale));
  }
  return proj_(at::cat(blocks, 2).transpose(1, 2).reshape({b, nq, d}));
}

at::Tensor AttentionImpl::query_weight() const { return cross_ ? q_->weight : qkv_->weight.narrow(0, 0, dim_); }

at::Tensor AttentionImpl::key_weight() const {
  return cross_ ? kv_->weight.narrow(0, 0, dim_) : qkv_->weight.narrow(0, dim_, dim_);
}

void AttentionImpl::copy_queries_to_keys() {
  torch::NoGradGuard no_grad;
  key_weight().copy_(query_weight());  // biases, where there are any, start at 0 in both
}

int64_t FeedForwardImpl::hidden_size(int64_t dim, double ratio, const std::string& kind) {
  return kind == "swiglu" ? static_cast<int64_t>(2.0 * ratio * static_cast<double>(dim) / 3.0)
                          : static_cast<int64_t>(ratio * static_cast<double>(dim));
}

FeedForwardImpl::FeedForwardImpl(int64_t dim, double ratio, const std::string& kind, bool bias)
    : swiglu_(kind == "swiglu") {
  TORCH_CHECK(kind == "swiglu" || kind == "gelu", "mlp kind '", kind, "'");
  const int64_t h = hidden_size(dim, ratio, kind);
  if (swiglu_) {
    w1_ = register_module("w1", torch::nn::Linear(torch::nn::LinearOptions(dim, h).bias(false)));
    w2_ = register_module("w2", torch::nn::Linear(torch::nn::LinearOptions(dim, h).bias(false)));
    w3_ = register_module("w3", torch::nn::Linear(torch::nn::LinearOptions(h, dim).bias(false)));
  } else {
    w1_ = register_module("fc1", torch::nn::Linear(torch::nn::LinearOptions(dim, h).bias(bias)));
    w3_ = register_module("fc2", torch::nn::Linear(torch::nn::LinearOptions(h, dim).bias(bias)));
  }
}

at::Tensor FeedForwardImpl::forward(const at::Tensor& x) {
  if (swiglu_) return w3_(at::silu(w1_(x)) * w2_(x));
  return w3_(at::gelu(w1_(x)));
}

namespace {
// A residual branch's output in fp32 (the residual stream stays fp32), through dropout while
// training. p = 0 skips the call, so the default draws no random numbers.
at::Tensor residual_branch(const at::Tensor& t, double p, bool training) {
  const at::Tensor f = t.to(at::kFloat);
  return p > 0 && training ? at::dropout(f, p, true) : f;
}
}  // namespace

EncoderBlockImpl::EncoderBlockImpl(const BlockOptions& o) : dropout_(o.dropout) {
  norm1_ = register_module("norm1", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  attn_ = register_module("attn", Attention(o.dim, o.heads, o.bias, false));
  norm2_ = register_module("norm2", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  mlp_ = register_module("mlp", FeedForward(o.dim, o.mlp_ratio, o.mlp, o.bias));
}

at::Tensor EncoderBlockImpl::branch(const at::Tensor& t) { return residual_branch(t, dropout_, is_training()); }

at::Tensor EncoderBlockImpl::forward(const at::Tensor& x, const AttentionMask& self_mask) {
  const at::Tensor h = norm1_(x);
  at::Tensor y = x + branch(attn_(h, h, self_mask));
  return y + branch(mlp_(norm2_(y)));
}

DecoderBlockImpl::DecoderBlockImpl(const BlockOptions& o) : dropout_(o.dropout) {
  norm1_ = register_module("norm1", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  self_attn_ = register_module("self_attn", Attention(o.dim, o.heads, o.bias, false));
  query_norm_ = register_module("query_norm", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  context_norm_ = register_module("context_norm", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  cross_attn_ = register_module("cross_attn", Attention(o.dim, o.heads, o.bias, true));
  norm2_ = register_module("norm2", Fp32LayerNorm(o.dim, 1e-6, o.norm_bias));
  mlp_ = register_module("mlp", FeedForward(o.dim, o.mlp_ratio, o.mlp, o.bias));
}

at::Tensor DecoderBlockImpl::forward(const at::Tensor& x, const at::Tensor& context, const AttentionMask& self_mask,
                                     const AttentionMask& cross_mask) {
  const at::Tensor h = norm1_(x);
  at::Tensor y = x + branch(self_attn_(h, h, self_mask));
  y = y + branch(cross_attn_(query_norm_(y), context_norm_(context), cross_mask));
  return y + branch(mlp_(norm2_(y)));
}

at::Tensor DecoderBlockImpl::branch(const at::Tensor& t) { return residual_branch(t, dropout_, is_training()); }

}  // namespace egom2p::models
