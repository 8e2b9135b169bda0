#include "models/sequence_vqvae.h"

#include "framework/distributed/collectives.h"
#include "framework/runtime/error.h"
#include "models/sincos_posemb.h"

#include <torch/torch.h>

#include <cmath>

namespace egom2p::models {
namespace F = torch::nn::functional;

TransformerBlockImpl::TransformerBlockImpl(int64_t dim, int64_t heads) : heads_(heads) {
  EGOM2P_CHECK(dim % heads == 0, UsageError, "transformer: width {} is not a multiple of {} heads", dim, heads);
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6)));
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6)));
  qkv_ = register_module("qkv", torch::nn::Linear(torch::nn::LinearOptions(dim, 3 * dim).bias(true)));
  proj_ = register_module("proj", torch::nn::Linear(dim, dim));
  fc1_ = register_module("fc1", torch::nn::Linear(dim, 4 * dim));
  fc2_ = register_module("fc2", torch::nn::Linear(4 * dim, dim));
}

at::Tensor TransformerBlockImpl::forward(const at::Tensor& x) {
  const int64_t b = x.size(0), n = x.size(1), d = x.size(2), hd = d / heads_;
  const at::Tensor qkv = qkv_(norm1_(x)).view({b, n, 3, heads_, hd}).permute({2, 0, 3, 1, 4});
  const at::Tensor attn =
      torch::softmax(qkv[0].matmul(qkv[1].transpose(-2, -1)) / std::sqrt(static_cast<double>(hd)), -1);
  at::Tensor y = x + proj_(attn.matmul(qkv[2]).transpose(1, 2).reshape({b, n, d}));
  return y + fc2_(F::gelu(fc1_(norm2_(y))));
}

at::Tensor masked_mse(const at::Tensor& prediction, const at::Tensor& target, const at::Tensor& mask,
                      bool global_batch) {
  // Equal shards: the mean over each rank's equally many elements averages to the global mean.
  if (!mask.defined()) return F::mse_loss(prediction, target);
  const at::Tensor m = mask.to(prediction.scalar_type()).unsqueeze(-1).expand_as(prediction);
  const at::Tensor diff = torch::where(m > 0, prediction - target, torch::zeros_like(prediction));  // NaN-safe
  const at::Tensor count = m.sum();
  return (diff * diff).sum() / (global_batch ? data_parallel_count(count) : count).clamp_min(1);
}

at::Tensor masked_velocity_mse(const at::Tensor& prediction, const at::Tensor& target, const at::Tensor& mask,
                               bool global_batch) {
  const int64_t n = prediction.size(1);
  const at::Tensor dp = prediction.narrow(1, 1, n - 1) - prediction.narrow(1, 0, n - 1);
  const at::Tensor dt = target.narrow(1, 1, n - 1) - target.narrow(1, 0, n - 1);
  if (!mask.defined()) return F::mse_loss(dp, dt);
  const at::Tensor m = mask.to(torch::kBool);
  return masked_mse(dp, dt, m.narrow(1, 1, n - 1).logical_and(m.narrow(1, 0, n - 1)), global_batch);
}

SequenceVqVae::SequenceVqVae(const SequenceVqVaeOptions& o) : options_(o) {
  const SequenceTokenizerConfig& c = o.config;
  EGOM2P_CHECK(o.frames % c.patch_size == 0, UsageError, "tokenizer: {} frames are not a multiple of patch {}",
               o.frames, c.patch_size);
  EGOM2P_CHECK(c.signal_weight == 0 || o.coding, UsageError,
               "tokenizer.signal_weight {}: only a modality that codes something other than its signal has a "
               "decoded signal to weigh (modalities.cam.token_coding: motion)",
               c.signal_weight);
  num_tokens_ = o.frames / c.patch_size;
  patch_ = register_module(
      "patch", torch::nn::Conv1d(torch::nn::Conv1dOptions(o.channels, c.dim, c.patch_size).stride(c.patch_size)));
  encoder_ = register_module("encoder", torch::nn::ModuleList());
  decoder_ = register_module("decoder", torch::nn::ModuleList());
  for (int64_t i = 0; i < c.num_layers; ++i) {
    encoder_->push_back(TransformerBlock(c.dim, c.num_heads));
    decoder_->push_back(TransformerBlock(c.dim, c.num_heads));
  }
  enc_norm_ = register_module("enc_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.dim}).eps(1e-6)));
  dec_norm_ = register_module("dec_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.dim}).eps(1e-6)));
  official_ = c.layout == "official";
  const int64_t hidden = official_ ? 4 * c.dim : c.dim;  // the official post-MLP: Mlp(dim, 4 dim, tanh)
  enc_mlp1_ = register_module("enc_mlp1", torch::nn::Linear(c.dim, hidden));
  enc_mlp2_ = register_module("enc_mlp2", torch::nn::Linear(hidden, c.dim));
  to_code_ = register_module("to_code", torch::nn::Linear(c.dim, c.code_dim));
  from_code_ = register_module("from_code", torch::nn::Linear(c.code_dim, c.dim));
  dec_mlp1_ = register_module("dec_mlp1", torch::nn::Linear(c.dim, hidden));
  dec_mlp2_ = register_module("dec_mlp2", torch::nn::Linear(hidden, c.dim));
  to_signal_ = register_module("to_signal", torch::nn::Linear(c.dim, c.patch_size * o.channels));
  CosineQuantizerOptions q;
  q.codebook_size = c.codebook_size;
  q.dim = c.code_dim;
  q.decay = o.decay;
  q.dead_threshold = o.dead_threshold;
  q.beta = o.beta;
  q.raw_codes = official_;
  quantizer_ = register_module("quantizer", CosineQuantizer(q));
  posemb_ = register_buffer("posemb", sincos_1d(num_tokens_, c.dim));
  mean_ = register_buffer("norm_mean", torch::zeros({o.channels}));
  std_ = register_buffer("norm_std", torch::ones({o.channels}));
}

void SequenceVqVae::set_normalization(const at::Tensor& mean, const at::Tensor& std) {
  EGOM2P_CHECK(mean.sizes() == mean_.sizes() && std.sizes() == std_.sizes(), UsageError,
               "tokenizer: normalization needs {} channels", options_.channels);
  EGOM2P_CHECK(std.gt(0).all().item<bool>(), UsageError, "tokenizer: normalization std must be positive");
  torch::NoGradGuard no_grad;
  mean_.copy_(mean);
  std_.copy_(std);
}

void SequenceVqVae::fit_normalization(const at::Tensor& x, const at::Tensor& mask) {
  if (!options_.config.normalize) return;
  const auto [mean, std] = channel_statistics(coded(x), mask);
  set_normalization(mean, std);
}

std::pair<at::Tensor, at::Tensor> SequenceVqVae::channel_statistics(const at::Tensor& x, const at::Tensor& mask) {
  const at::Tensor flat = x.reshape({-1, x.size(-1)}).to(torch::kDouble);
  const at::Tensor m = mask.defined() ? mask.reshape({-1}).to(torch::kBool) : torch::ones({flat.size(0)}, torch::kBool);
  const at::Tensor v = flat.index({m});
  EGOM2P_CHECK(v.size(0) > 1, DataError, "tokenizer: fewer than 2 valid samples to normalize by");
  const at::Tensor mean = v.mean(0);
  // Floor: 1e-3 of the largest channel's spread (and an absolute 1e-6), so a (nearly) constant
  // channel, such as a rotation entry that barely moves, is not amplified into noise.
  at::Tensor std = v.std(0, /*unbiased=*/false);
  std = std.clamp_min(std::max(1e-6, 1e-3 * std.max().item<double>()));
  return {mean.to(torch::kFloat), std.to(torch::kFloat)};
}

at::Tensor SequenceVqVae::latents(const at::Tensor& x, const at::Tensor& mask) {
  EGOM2P_CHECK(x.dim() == 3 && x.size(1) == options_.frames && x.size(2) == options_.channels, DataError,
               "tokenizer: expected [B, {}, {}] input", options_.frames, options_.channels);
  at::Tensor in = standardize(coded(x));
  if (mask.defined()) in = torch::where(mask.unsqueeze(-1).to(torch::kBool), in, torch::zeros_like(in));  // x * mask
  at::Tensor h = patch_(in.transpose(1, 2)).transpose(1, 2) + posemb_;  // [B, tokens, dim]
  for (const auto& block : *encoder_) h = block->as<TransformerBlockImpl>()->forward(h);
  if (official_) {
    h = h + enc_mlp2_(torch::tanh(enc_mlp1_(enc_norm_(h))));  // x + post_mlp(norm_mlp(x))
  } else {
    h = enc_norm_(h);
    h = h + enc_mlp2_(torch::tanh(enc_mlp1_(h)));  // residual tanh MLP
  }
  // fp32 out of a bf16 autocast scope: the quantizer's assignment, EMA and commitment, and the
  // reconstruction loss, stay in full precision.
  return to_code_(h).to(torch::kFloat);
}

at::Tensor SequenceVqVae::reconstruct_standardized(const at::Tensor& codes) {
  at::Tensor h = from_code_(codes) + posemb_;
  for (const auto& block : *decoder_) h = block->as<TransformerBlockImpl>()->forward(h);
  const int64_t b = codes.size(0);
  if (!official_) {
    h = dec_norm_(h);
    h = h + dec_mlp2_(torch::tanh(dec_mlp1_(h)));
    return to_signal_(h).to(torch::kFloat).reshape({b, options_.frames, options_.channels});
  }
  h = h + dec_mlp2_(torch::tanh(dec_mlp1_(dec_norm_(h))));
  // The official out_proj's outputs are channel-major within a token: 'b nt (c pt) -> b (nt pt) c'.
  return to_signal_(h)
      .to(torch::kFloat)
      .view({b, num_tokens_, options_.channels, options_.config.patch_size})
      .transpose(2, 3)
      .reshape({b, options_.frames, options_.channels});
}

SequenceVqVae::Forward SequenceVqVae::forward(const at::Tensor& x, const at::Tensor& mask) {
  Forward out;
  out.quantizer = quantizer_->forward(latents(x, mask));
  out.reconstruction = reconstruct_standardized(out.quantizer.quantized);
  return out;
}

at::Tensor SequenceVqVae::encode(const at::Tensor& x, const at::Tensor& mask) {
  return quantizer_->assign(latents(x, mask));
}

at::Tensor SequenceVqVae::decode(const at::Tensor& tokens) {
  EGOM2P_CHECK(tokens.dim() == 2 && tokens.size(1) == num_tokens_, DataError, "tokenizer: expected [B, {}] tokens",
               num_tokens_);
  return signal_of(reconstruct_standardized(quantizer_->lookup(tokens)));
}

void SequenceVqVae::set_training_progress(double fraction_done) {
  quantizer_->set_update_codebook(fraction_done < options_.config.codebook_updates_until);
}

at::Tensor SequenceVqVae::code_vectors() {
  torch::NoGradGuard no_grad;
  return quantizer_->lookup(torch::arange(codebook_size(), torch::kLong).to(quantizer_->codebook().device()))
      .to(torch::kFloat)
      .cpu();
}

TokenizerLoss SequenceVqVae::loss(const at::Tensor& x, const at::Tensor& mask) {
  const Forward f = forward(x, mask);
  const at::Tensor target = standardize(coded(x));
  const at::Tensor loss_mask = options_.masked_loss ? mask : at::Tensor();
  const bool global = is_training();  // a training step of a possibly data-parallel run
  const at::Tensor rec = masked_mse(f.reconstruction, target, loss_mask, global);
  TokenizerLoss l;
  l.total = rec + f.quantizer.commitment;
  if (options_.config.velocity_weight > 0) {
    const at::Tensor vel = masked_velocity_mse(f.reconstruction, target, loss_mask, global);
    l.total = l.total + options_.config.velocity_weight * vel;
    l.stats["velocity"] = vel.item<double>();
  }
  if (options_.config.signal_weight > 0) {  // the constructor checked that there is a coding
    // The signal itself: a coded step's small error, integrated along the clip, is a large one.
    const at::Tensor sig = masked_mse(signal_of(f.reconstruction), x, loss_mask, global);
    l.total = l.total + options_.config.signal_weight * sig;
    l.stats["signal"] = sig.item<double>();
  }
  l.reconstruction = rec.detach();
  l.commitment = f.quantizer.commitment.detach();
  l.stats["usage"] = f.quantizer.usage;
  l.stats["perplexity"] = f.quantizer.perplexity;
  l.stats["codes_replaced"] = static_cast<double>(f.quantizer.codes_replaced);
  l.stats["live_codes"] = quantizer_->live_fraction();
  return l;
}

}  // namespace egom2p::models
