#include "models/egom2p_model.h"

#include "framework/distributed/collectives.h"

#include "framework/config/config.h"
#include "framework/runtime/error.h"
#include "framework/tokens/sample_stream.h"
#include "framework/util/text_util.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

namespace egom2p::models {

void EgoM2PConfig::visit(ConfigVisitor& v) {
  v.key("dim", dim, "model width D (3D positions fill 6 * (D / 6) channels)").positive();
  v.key("encoder_layers", encoder_layers, "encoder blocks").positive();
  v.key("decoder_layers", decoder_layers, "decoder blocks").positive();
  v.key("heads", heads, "attention heads").positive();
  v.key("mlp_ratio", mlp_ratio, "MLP hidden size / D (SwiGLU uses 2/3 of it)").positive();
  v.key("mlp", mlp, "MLP kind: swiglu (no biases, EgoM2P) or gelu").one_of({"swiglu", "gelu"});
  v.key("bias", bias, "biases in attention and GELU-MLP linears");
  v.key("norm_bias", norm_bias, "LayerNorms with a bias (as the official GELU models have)");
  v.key("context_bias", context_bias,
        "a bias in the projection of the encoder output the decoder reads (as the official models have)");
  v.key("register_tokens", register_tokens, "learned tokens prepended to every encoder input, attended to like inputs")
      .in_range(int64_t{0}, int64_t{1024});
  v.key("tie_heads", tie_heads,
        "output heads share their modality's encoder token embedding (false: heads of their own, the official layout)");
  v.key("token_embedding_std", token_embedding_std, "std of the normal init of the token embeddings").positive();
  v.key("code_embeddings", code_embeddings,
        "each code's embedding adds a learned projection of its tokenizer vector (FSQ levels, VQ codebook), and the "
        "head scores codes through it too: codes that decode alike start alike (the learned part starts at 0)");
  v.key("attention_init", attention_init,
        "xavier (4M, the paper) or mimetic: each attention's keys start as a copy of its queries, so attention "
        "starts out on the tokens that resemble the query (the same position, the same code) and a small model "
        "learns to read its inputs in fewer steps")
      .one_of({"xavier", "mimetic"});
  v.key("dropout", dropout, "dropout on each block's residual branches while training (0: none)").in_range(0.0, 0.9);
  v.key("loss_weights", loss_weights,
        "modality=w entries (e.g. [gaze=4]): a modality's weight in the loss's mean over modalities, default 1; the "
        "mean gives every modality with targets an equal share of the gradient, whatever share of the samples "
        "targets it");
  v.key("code_smoothing", code_smoothing,
        "modality=s entries (e.g. [gaze=1]): that modality's loss targets a Gaussian over the codes whose tokenizer "
        "vectors lie near the true one's, of width s x the median nearest-code distance, instead of the true code "
        "alone; logged cross-entropies stay the plain ones");
  if (v.reading() && dim % heads != 0) v.fail("heads", fmt::format("dim {} is not a multiple of heads {}", dim, heads));
  if (v.reading()) {
    for (const std::string& entry : loss_weights) {
      std::string name;
      double w = 0;
      if (!parse_loss_weight(entry, name, w))
        v.fail("loss_weights", fmt::format("'{}': expected modality=w with w >= 0, e.g. gaze=4", entry));
    }
    for (const std::string& entry : code_smoothing) {
      std::string name;
      double s = 0;
      if (!parse_loss_weight(entry, name, s) || s <= 0)
        v.fail("code_smoothing", fmt::format("'{}': expected modality=s with s > 0, e.g. gaze=1", entry));
    }
  }
}

bool EgoM2PConfig::reads_code_vectors(const std::string& modality) const {
  return code_embeddings || std::any_of(code_smoothing.begin(), code_smoothing.end(), [&](const std::string& e) {
           std::string name;
           double s = 0;
           return parse_named_number(e, name, s) && name == modality;
         });
}

bool parse_loss_weight(const std::string& entry, std::string& name, double& weight) {
  return parse_named_number(entry, name, weight) && std::isfinite(weight) && weight >= 0;
}

at::Tensor smoothed_code_targets(const at::Tensor& vectors, double width) {
  TORCH_CHECK(vectors.dim() == 2 && vectors.size(0) >= 2, "smoothed_code_targets: vectors are ", vectors.sizes(),
              ", expected [V >= 2, d]");
  TORCH_CHECK(width > 0 && std::isfinite(width), "smoothed_code_targets: width ", width, " is not > 0");
  const at::Tensor v = vectors.to(at::kDouble);
  const at::Tensor d2 = (v.pow(2).sum(1, true) + v.pow(2).sum(1).unsqueeze(0) - 2 * v.mm(v.t())).clamp_min(0);
  const int64_t n = v.size(0);
  const at::Tensor others =
      d2.masked_fill(at::eye(n, d2.options().dtype(at::kBool)), std::numeric_limits<double>::infinity());
  // The median nearest-code distance sets the scale: a code's neighbours share its target
  // whatever the quantizer's units (unit-norm VQ codes, FSQ levels). Duplicate codes (distance 0)
  // are skipped so that they cannot make the scale 0.
  const at::Tensor nearest = std::get<0>(others.min(1));
  const at::Tensor positive = nearest.masked_select(nearest > 0);
  TORCH_CHECK(positive.numel() > 0, "smoothed_code_targets: all ", n, " code vectors are equal");
  const double r2 = positive.median().item<double>();
  return at::softmax(-d2 / (2 * width * width * r2), 1).to(at::kFloat).contiguous();
}
EGOM2P_REGISTER_CONFIG_SECTION(EgoM2PConfig, "model", "the EgoM2P encoder-decoder (design.md §8)");

EgoM2PImpl::EgoM2PImpl(const EgoM2PConfig& config, std::vector<ModalitySpec> modalities)
    : config_(config), modalities_(std::move(modalities)) {
  TORCH_CHECK(!modalities_.empty(), "EgoM2P: no modalities");
  EGOM2P_CHECK(config.attention_init == "xavier" || config.attention_init == "mimetic", UsageError,
               "model.attention_init: '{}' (expected xavier or mimetic)", config.attention_init);
  read_loss_settings();
  build_embeddings();
  build_blocks();
  init_weights();
}

// model.loss_weights and model.code_smoothing, per modality.
void EgoM2PImpl::read_loss_settings() {
  // The index of the modality a model.<key> entry names, or a UsageError that lists the model's.
  const auto modality_named = [&](const char* key, const std::string& entry, const std::string& name) {
    const auto it =
        std::find_if(modalities_.begin(), modalities_.end(), [&](const ModalitySpec& m) { return m.name == name; });
    const auto names = [&] {  // for the message only: built when the check fails
      std::vector<std::string> all;
      for (const ModalitySpec& m : modalities_) all.push_back(m.name);
      return join(all, ", ");
    };
    EGOM2P_CHECK(it != modalities_.end(), UsageError, "model.{}: '{}' names no modality of the model ({})", key, entry,
                 names());
    return static_cast<size_t>(it - modalities_.begin());
  };
  loss_weight_.assign(modalities_.size(), 1.0);
  for (const std::string& entry : config_.loss_weights) {
    std::string name;
    double w = 0;
    EGOM2P_CHECK(parse_loss_weight(entry, name, w), UsageError, "model.loss_weights: '{}' is not modality=w (w >= 0)",
                 entry);
    loss_weight_[modality_named("loss_weights", entry, name)] = w;
  }
  smoothed_targets_.resize(modalities_.size());
  for (const std::string& entry : config_.code_smoothing) {
    std::string name;
    double s = 0;
    EGOM2P_CHECK(parse_loss_weight(entry, name, s) && s > 0, UsageError,
                 "model.code_smoothing: '{}' is not modality=s (s > 0)", entry);
    const size_t m = modality_named("code_smoothing", entry, name);
    const at::Tensor& v = modalities_[m].code_vectors;
    EGOM2P_CHECK(v.defined(), UsageError,
                 "model.code_smoothing: '{}': the tokenizer of {} gives no code vectors to smooth over", entry, name);
    TORCH_CHECK(v.dim() == 2 && v.size(0) == modalities_[m].vocab_size, "EgoM2P: ", name, " code vectors are ",
                v.sizes(), ", expected [", modalities_[m].vocab_size, ", d]");
    smoothed_targets_[m] = smoothed_code_targets(v.cpu(), s);
  }
}

// Per modality: the token embedding, the head (untied), the code projections, the modality
// embedding and the positions.
void EgoM2PImpl::build_embeddings() {
  const int64_t d = config_.dim;
  token_embeddings_ = register_module("token_embeddings", torch::nn::ModuleList());
  heads_ = register_module("heads", torch::nn::ModuleList());
  for (const ModalitySpec& m : modalities_) {
    TORCH_CHECK(m.posemb.dim() == 2 && m.posemb.size(1) == d, "EgoM2P: ", m.name, " positions are ", m.posemb.sizes(),
                ", expected [n, ", d, "]");
    const bool codes = config_.code_embeddings && m.code_vectors.defined();
    torch::nn::Embedding emb(m.vocab_size, d);
    if (codes)
      torch::nn::init::zeros_(emb->weight);
    else
      torch::nn::init::normal_(emb->weight, 0.0, config_.token_embedding_std);
    token_embeddings_->push_back(emb);
    token_embedding_.push_back(emb);
    if (!config_.tie_heads) {
      torch::nn::Linear head(torch::nn::LinearOptions(d, m.vocab_size).bias(false));
      torch::nn::init::xavier_uniform_(head->weight);
      heads_->push_back(head);
      head_.push_back(head);
    }
    code_vectors_.emplace_back();
    code_in_.emplace_back(nullptr);
    code_out_.emplace_back(nullptr);
    if (codes) add_code_projections(m);
    modality_embedding_.push_back(register_parameter("modality_embedding_" + m.name, torch::randn({d}) * 0.02));
    posemb_.push_back(register_buffer("posemb_" + m.name, m.posemb.to(at::kFloat).contiguous()));
  }
}

// The code vectors' projections into the embedding table and out of the head (code_embeddings).
void EgoM2PImpl::add_code_projections(const ModalitySpec& m) {
  const int64_t d = config_.dim;
  TORCH_CHECK(m.code_vectors.dim() == 2 && m.code_vectors.size(0) == m.vocab_size, "EgoM2P: ", m.name,
              " code vectors are ", m.code_vectors.sizes(), ", expected [", m.vocab_size, ", d]");
  // Standardized per dimension, so a projection's init sets the scale whatever the quantizer's.
  const at::Tensor v = m.code_vectors.to(at::kFloat);
  const at::Tensor standardized = (v - v.mean(0)) / v.std(0).clamp_min(1e-6);
  const int64_t dc = v.size(1);
  code_vectors_.back() = register_buffer("code_vectors_" + m.name, standardized.contiguous());
  code_in_.back() =
      register_module("code_in_" + m.name, torch::nn::Linear(torch::nn::LinearOptions(dc, d).bias(false)));
  // Each embedding dimension starts with the std a learned embedding would have.
  torch::nn::init::normal_(code_in_.back()->weight, 0.0,
                           config_.token_embedding_std / std::sqrt(static_cast<double>(dc)));
  if (!config_.tie_heads) {
    code_out_.back() =
        register_module("code_out_" + m.name, torch::nn::Linear(torch::nn::LinearOptions(d, dc).bias(false)));
    // Zero: the head starts as the plain one (a random projection onto unit-variance vectors
    // gives logits of std ~7 at D 256, and the first steps blew up).
    torch::nn::init::zeros_(code_out_.back()->weight);
  }
}

void EgoM2PImpl::build_blocks() {
  const int64_t d = config_.dim;
  mask_token_ = register_parameter("mask_token", torch::randn({d}) * 0.02);
  if (config_.register_tokens > 0)
    register_tokens_ = register_parameter("register_tokens", torch::randn({config_.register_tokens, d}) * 0.02);
  const auto b = BlockOptions(d, config_.heads)
                     .mlp_ratio(config_.mlp_ratio)
                     .mlp(config_.mlp)
                     .bias(config_.bias)
                     .norm_bias(config_.norm_bias)
                     .dropout(config_.dropout);
  encoder_ = register_module("encoder", torch::nn::ModuleList());
  decoder_ = register_module("decoder", torch::nn::ModuleList());
  for (int64_t i = 0; i < config_.encoder_layers; ++i) {
    encoder_blocks_.push_back(EncoderBlock(b));
    encoder_->push_back(encoder_blocks_.back());
  }
  for (int64_t i = 0; i < config_.decoder_layers; ++i) {
    decoder_blocks_.push_back(DecoderBlock(b));
    decoder_->push_back(decoder_blocks_.back());
  }
  encoder_norm_ = register_module("encoder_norm", Fp32LayerNorm(Fp32LayerNormOptions(d).bias(config_.norm_bias)));
  decoder_norm_ = register_module("decoder_norm", Fp32LayerNorm(Fp32LayerNormOptions(d).bias(config_.norm_bias)));
  const bool context_bias = config_.bias || config_.context_bias;
  context_proj_ = register_module("context_proj", torch::nn::Linear(torch::nn::LinearOptions(d, d).bias(context_bias)));
}

void EgoM2PImpl::init_weights() {
  // Xavier-uniform linears with zero biases (design.md §8); the heads were done above.
  for (auto* list : {&encoder_, &decoder_})
    for (auto& block : **list)
      for (auto& p : block->named_parameters()) {
        if (p.value().dim() == 2)
          torch::nn::init::xavier_uniform_(p.value());
        else if (p.key().find("bias") != std::string::npos)
          torch::nn::init::zeros_(p.value());
      }
  torch::nn::init::xavier_uniform_(context_proj_->weight);
  if (context_proj_->bias.defined()) torch::nn::init::zeros_(context_proj_->bias);
  if (config_.attention_init == "mimetic") {
    for (auto& block : encoder_blocks_) block->mimetic_init();
    for (auto& block : decoder_blocks_) block->mimetic_init();
  }
}

std::vector<at::Tensor> EgoM2PImpl::no_decay_parameters() const {
  std::vector<at::Tensor> out(modality_embedding_.begin(), modality_embedding_.end());
  out.push_back(mask_token_);
  for (const auto& p : parameters())
    if (p.dim() <= 1) out.push_back(p);  // norm weights, biases (the vectors above again: harmless)
  return out;
}

namespace {
/// Calls fn(m, idx) for each modality m with positions in `modality` (flattened indices idx)
/// and scatters the [n, D] rows it returns into a [B, N, D] tensor (zeros elsewhere).
template <class F>
at::Tensor per_modality_rows(const at::Tensor& modality, int64_t num_modalities, int64_t dim, F fn) {
  const at::Tensor flat = modality.reshape({-1});
  at::Tensor out = at::zeros({flat.size(0), dim}, at::kFloat);
  for (int64_t m = 0; m < num_modalities; ++m) {
    const at::Tensor idx = (flat == m).nonzero().squeeze(1);
    if (idx.numel() == 0) continue;
    out = out.index_put({idx}, fn(m, idx).to(at::kFloat));
  }
  return out.view({modality.size(0), modality.size(1), dim});
}
}  // namespace

at::Tensor EgoM2PImpl::embedding_table(size_t m) {
  const at::Tensor& w = token_embedding_[m]->weight;
  return code_in_[m] ? w + code_in_[m](code_vectors_[m]) : w;
}

at::Tensor EgoM2PImpl::head_logits(size_t m, const at::Tensor& h) {
  if (config_.tie_heads) return at::linear(h, embedding_table(m));
  at::Tensor logits = head_[m](h);
  if (code_out_[m]) logits = logits + at::linear(code_out_[m](h), code_vectors_[m]);
  return logits;
}

at::Tensor EgoM2PImpl::embed(const at::Tensor& tokens, const at::Tensor& modality, const at::Tensor& position,
                             bool decoder) {
  const at::Tensor flat_tokens = tokens.reshape({-1}), flat_pos = position.reshape({-1});
  return per_modality_rows(
      modality, static_cast<int64_t>(modalities_.size()), config_.dim, [&](int64_t m, const at::Tensor& idx) {
        const at::Tensor pos = posemb_[m].index_select(0, flat_pos.index_select(0, idx)) + modality_embedding_[m];
        if (decoder) return mask_token_ + pos;
        return embedding_table(static_cast<size_t>(m)).index_select(0, flat_tokens.index_select(0, idx)) + pos;
      });
}

at::Tensor EgoM2PImpl::positional(const at::Tensor& modality, const at::Tensor& position) {
  const at::Tensor flat_pos = position.reshape({-1});
  return per_modality_rows(modality, static_cast<int64_t>(modalities_.size()), config_.dim,
                           [&](int64_t m, const at::Tensor& idx) {
                             return posemb_[m].index_select(0, flat_pos.index_select(0, idx)) + modality_embedding_[m];
                           });
}

EgoM2PImpl::Context EgoM2PImpl::encode(const TokenBatch& batch) {
  at::Tensor x = embed(batch.input_tokens, batch.input_modality, batch.input_position, false);
  at::Tensor emb = positional(batch.input_modality, batch.input_position);
  at::Tensor valid = batch.input_mask;
  if (register_tokens_.defined()) {  // first, with no position or modality of their own
    const int64_t b = x.size(0), r = register_tokens_.size(0);
    x = at::cat({register_tokens_.to(at::kFloat).unsqueeze(0).expand({b, r, -1}), x}, 1);
    emb = at::cat({at::zeros({b, r, config_.dim}, emb.options()), emb}, 1);
    valid = at::cat({at::ones({b, r}, valid.options()), valid}, 1);
  }
  // Keys that are padding are never attended to (queries at padding are computed and ignored).
  const AttentionMask mask = attention_mask(valid.unsqueeze(1).expand({-1, x.size(1), -1}));
  for (auto& block : encoder_blocks_) x = block(x, mask);
  x = encoder_norm_(x);
  // The context adds the encoder's own positions and modalities again (4M: decoder_proj_context).
  return {context_proj_(x).to(at::kFloat) + emb, valid};
}

EgoM2POutput EgoM2PImpl::forward(const TokenBatch& batch) {
  const Context context = encode(batch);
  at::Tensor y = embed(batch.target_tokens, batch.target_modality, batch.target_position, true);
  const at::Tensor& tm = batch.target_modality;
  const at::Tensor valid = batch.target_mask;
  // Self-attention only among valid targets of the same modality; cross-attention to valid inputs.
  const at::Tensor same = tm.unsqueeze(2).eq(tm.unsqueeze(1)) & valid.unsqueeze(1) & valid.unsqueeze(2);
  const AttentionMask self_mask = attention_mask(same);
  const AttentionMask cross_mask = attention_mask(context.valid.unsqueeze(1).expand({-1, y.size(1), -1}));
  for (auto& block : decoder_blocks_) y = block(y, context.values, self_mask, cross_mask);
  y = decoder_norm_(y);

  EgoM2POutput out;
  out.modality_ce.resize(modalities_.size());
  const at::Tensor flat = y.reshape({-1, config_.dim});
  const at::Tensor flat_mod = tm.reshape({-1}), flat_valid = valid.reshape({-1});
  const at::Tensor flat_tokens = batch.target_tokens.reshape({-1});
  const auto num_modalities = static_cast<int64_t>(modalities_.size());
  // Target tokens per modality; while training, over the global batch of a data-parallel run
  // (this rank's share of it, data_parallel_count), so that the ranks' losses add up to the
  // global batch's loss exactly: per-modality CE = its summed CE / its token count.
  at::Tensor count = at::bincount(flat_mod.masked_select(flat_valid), {}, num_modalities).to(at::kDouble);
  if (is_training()) count = data_parallel_count(count);
  const std::vector<double> n(count.data_ptr<double>(), count.data_ptr<double>() + num_modalities);
  std::vector<at::Tensor> losses;
  std::vector<double> weights;  // of `losses`
  for (size_t m = 0; m < modalities_.size(); ++m) {
    const at::Tensor idx = (flat_mod.eq(static_cast<int64_t>(m)) & flat_valid).nonzero().squeeze(1);
    if (idx.numel() == 0) {
      out.logits.push_back(at::empty({0, modalities_[m].vocab_size}));
      // Targets on other ranks only: this rank's share of the modality's loss is 0 (with a graph).
      if (n[m] > 0) {
        losses.push_back(out.modality_ce[m] = y.sum() * 0.0);
        weights.push_back(loss_weight_[m]);
      }
      continue;
    }
    const at::Tensor h = flat.index_select(0, idx);
    const at::Tensor logits = head_logits(m, h);
    const at::Tensor truth = flat_tokens.index_select(0, idx);
    at::Tensor ce;
    if (smoothed_targets_[m].defined()) {
      // One log-softmax for both: the plain CE that is logged and the smoothed one that is trained.
      at::Tensor& q = smoothed_targets_[m];
      if (q.device() != logits.device()) q = q.to(logits.device());
      const at::Tensor log_p = at::log_softmax(logits.to(at::kFloat), 1);
      ce = at::nll_loss(log_p, truth, {}, at::Reduction::Sum) / n[m];
      losses.push_back(-(q.index_select(0, truth) * log_p).sum() / n[m]);
    } else {
      ce = at::cross_entropy_loss(logits.to(at::kFloat), truth, {}, at::Reduction::Sum) / n[m];
      losses.push_back(ce);
    }
    out.modality_ce[m] = ce;
    out.logits.push_back(logits);
    weights.push_back(loss_weight_[m]);
  }
  // No targets at all (cannot happen with positive budgets): a zero that still has a graph.
  // The mean over them (design.md §8), weighted by model.loss_weights when those differ.
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  const bool equal = std::adjacent_find(weights.begin(), weights.end(), std::not_equal_to<>()) == weights.end();
  if (losses.empty() || total <= 0) {
    out.loss = y.sum() * 0.0;  // no targets (not with positive budgets), or only weight-0 ones: a zero with a graph
  } else if (equal) {
    out.loss = at::stack(losses).mean();
  } else {
    out.loss = at::zeros({}, losses.front().options());
    for (size_t k = 0; k < losses.size(); ++k) out.loss = out.loss + losses[k] * (weights[k] / total);
  }
  return out;
}

double egom2p_training_flops(const EgoM2PConfig& c, const std::vector<int64_t>& vocab_sizes, int64_t batch,
                             int64_t n_in, int64_t n_tgt, const std::vector<int64_t>& targets) {
  const double d = static_cast<double>(c.dim);
  const double h = static_cast<double>(FeedForwardImpl::hidden_size(c.dim, c.mlp_ratio, c.mlp));
  const double mlp = (c.mlp == "swiglu" ? 3.0 : 2.0) * d * h;
  const double ni = static_cast<double>(n_in), nt = static_cast<double>(n_tgt);
  const double enc = ni * (4 * d * d + mlp) + 2 * ni * ni * d;  // linears; QK^T and AV
  const double dec = nt * (4 * d * d + 2 * d * d + mlp) + ni * 2 * d * d + 2 * nt * nt * d + 2 * nt * ni * d;
  double macs = static_cast<double>(batch) * (static_cast<double>(c.encoder_layers) * enc +
                                              static_cast<double>(c.decoder_layers) * dec + ni * d * d);
  for (size_t m = 0; m < vocab_sizes.size() && m < targets.size(); ++m)
    macs += static_cast<double>(targets[m]) * d * static_cast<double>(vocab_sizes[m]);
  return 6.0 * macs;
}

int64_t egom2p_parameter_formula(const EgoM2PConfig& c, const std::vector<int64_t>& vocab_sizes,
                                 const std::vector<int64_t>& code_dims) {
  const int64_t d = c.dim, h = FeedForwardImpl::hidden_size(d, c.mlp_ratio, c.mlp);
  const int64_t bias = c.bias ? 1 : 0;
  const int64_t attention = 4 * d * d + bias * 4 * d;
  const int64_t mlp = c.mlp == "swiglu" ? 3 * d * h : 2 * d * h + bias * (h + d);
  int64_t n = d + c.register_tokens * d;  // mask token, registers
  for (int64_t v : vocab_sizes) n += v * d + d + (c.tie_heads ? 0 : v * d);
  if (c.code_embeddings)
    for (int64_t dc : code_dims) n += dc * d * (c.tie_heads ? 1 : 2);  // code_in (and code_out)
  const int64_t norm = c.norm_bias ? 2 * d : d;
  n += c.encoder_layers * (2 * norm + attention + mlp);
  n += c.decoder_layers * (4 * norm + 2 * attention + mlp);
  n += 2 * norm + d * d + (c.bias || c.context_bias ? d : 0);  // final norms, context projection
  return n;
}

}  // namespace egom2p::models
