#pragma once
// The EgoM2P encoder-decoder (design.md §8; 4M's fm.py): per-modality token embeddings, a modality
// embedding shared by encoder and decoder, fixed sin-cos positions (1D or 3D, from the modality
// plugins), pre-norm encoder blocks over the visible input tokens, a decoder that starts from a
// learned mask token at each target position, attends to the targets of its own modality and to
// the projected encoder output, and per-modality heads (tied to the token embeddings or not).
// Loss: cross-entropy per modality over its target tokens, averaged over the modalities that
// have targets.

#include "framework/config/config_visitor.h"
#include "framework/training/trainer.h"
#include "models/transformer_layers.h"

#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/embedding.h>

#include <map>
#include <string>
#include <vector>

namespace egom2p {
struct TokenBatch;  // framework/tokens/sample_stream.h
}

namespace egom2p::models {

/// `model:` — sizes of the encoder-decoder (design.md §1.1: tiny D 256, 4 + 4, 4 heads).
struct EgoM2PConfig {
  int64_t dim = 256;
  int64_t encoder_layers = 4;
  int64_t decoder_layers = 4;
  int64_t heads = 4;
  double mlp_ratio = 4.0;
  std::string mlp = "swiglu";         // swiglu (no biases) | gelu
  bool bias = false;                  // attention / GELU-MLP biases
  bool norm_bias = false;             // LayerNorm biases (the official GELU models)
  bool context_bias = false;          // a bias in the context projection (the official models have one)
  int64_t register_tokens = 0;        // learned tokens prepended to every encoder input (4M's registers)
  bool tie_heads = true;              // heads share their modality's token embedding
  double token_embedding_std = 0.02;  // init of the token embeddings (design.md §8: N(0, 0.02))
  bool code_embeddings = false;       // embeddings and heads also read each code's tokenizer vector
  double dropout = 0;                 // residual dropout in every block while training (0: none)
  // "xavier" (design.md §8, 4M) or "mimetic": every attention's key projection starts as a copy of its
  // query projection (docs/pretraining.md, "The model").
  std::string attention_init = "xavier";
  // "gaze=4": that modality's weight in the loss's mean over modalities (default 1 each). The mean
  // gives each modality with targets an equal share of the gradient however many samples target
  // it, so a mixture that spends more samples on a task does not learn it faster; a weight does.
  std::vector<std::string> loss_weights;
  // "gaze=1": that modality's cross-entropy target is spread over the codes whose tokenizer
  // vectors lie near the true one's (a Gaussian of width s x the median nearest-code distance),
  // so a prediction one code off still earns credit (docs/pretraining.md, "The model").
  std::vector<std::string> code_smoothing;
  void visit(ConfigVisitor& v);
  /// Whether the model reads `modality`'s code vectors (ModalitySpec::code_vectors): with
  /// code_embeddings, or a code_smoothing entry that names it.
  bool reads_code_vectors(const std::string& modality) const;
};

/// "gaze=4" -> (gaze, 4); false unless it is name=w with a finite w >= 0.
bool parse_loss_weight(const std::string& entry, std::string& name, double& weight);

/// [V, V]: row c is softmax over c' of -|v_c - v_c'|^2 / (2 (width * r)^2), where r is the median
/// over codes of the distance to the nearest other code. `vectors` [V, d] are the codes' tokenizer
/// vectors. width > 0.
at::Tensor smoothed_code_targets(const at::Tensor& vectors, double width);

/// What the model knows of one modality: its vocabulary and token positions.
struct ModalitySpec {
  ModalitySpec(std::string name, int64_t vocab_size, at::Tensor posemb, at::Tensor code_vectors = {})
      : name(std::move(name)),
        vocab_size(vocab_size),
        posemb(std::move(posemb)),
        code_vectors(std::move(code_vectors)) {}
  std::string name;
  int64_t vocab_size = 0;
  at::Tensor posemb;  // [num_tokens, dim] fixed sin-cos positions (Modality::posemb)
  /// [vocab_size, d] the tokenizer's vector of each code (Tokenizer::code_vectors), or undefined.
  /// Read only with model.code_embeddings or model.code_smoothing.
  at::Tensor code_vectors;
};

struct EgoM2POutput {
  at::Tensor loss;  // scalar: mean over modalities with targets (loss_weights)
  // Cross-entropy of each modality with targets against its true codes (with code_smoothing the
  // loss uses the smoothed targets; this stays the plain CE, comparable across runs).
  // Per modality, in the model's order; undefined where it has no targets in the global batch.
  std::vector<at::Tensor> modality_ce;
  std::vector<at::Tensor> logits;  // per modality: [n_m, V_m] at its target positions (batch-major order)
};

class EgoM2PImpl : public torch::nn::Module, public DeclaresNoDecay {
 public:
  EgoM2PImpl(const EgoM2PConfig& config, std::vector<ModalitySpec> modalities);

  /// Encoder + decoder on a collated batch; logits only at target positions.
  EgoM2POutput forward(const TokenBatch& batch);
  /// The context the decoder attends to, [B, R + Nin, D] (the register tokens first), and the
  /// keys of it that are valid.
  struct Context {
    at::Tensor values, valid;
  };
  Context encode(const TokenBatch& batch);

  const EgoM2PConfig& config() const { return config_; }
  const std::vector<ModalitySpec>& modalities() const { return modalities_; }
  /// Parameters weight decay must not touch (design.md §9): modality embeddings, the mask token,
  /// norms and biases. Token embeddings (tied to the heads) are decayed.
  std::vector<at::Tensor> no_decay_parameters() const override;

 private:
  void read_loss_settings();
  void build_embeddings();
  void add_code_projections(const ModalitySpec& m);
  void build_blocks();
  void init_weights();
  /// token emb + pos emb + mod emb (encoder) or mask token + pos emb + mod emb (decoder) at each
  /// position of `modality` [B, N] (-1: padding, left zero).
  at::Tensor embed(const at::Tensor& tokens, const at::Tensor& modality, const at::Tensor& position, bool decoder);
  at::Tensor positional(const at::Tensor& modality, const at::Tensor& position);
  /// [V_m, D]: the learned table, plus the projected code vectors with code_embeddings.
  at::Tensor embedding_table(size_t m);
  at::Tensor head_logits(size_t m, const at::Tensor& h);

  EgoM2PConfig config_;
  std::vector<double> loss_weight_;  // per modality, from config_.loss_weights
  // Per modality: [V_m, V_m] rows of the smoothed target distribution (code_smoothing), or
  // undefined. Not a buffer: a loss setting, not model state, so checkpoints do not depend on it.
  std::vector<at::Tensor> smoothed_targets_;
  std::vector<ModalitySpec> modalities_;
  torch::nn::ModuleList token_embeddings_, heads_;
  std::vector<torch::nn::Embedding> token_embedding_;
  std::vector<torch::nn::Linear> head_;
  // With code_embeddings, per modality that has code vectors (else undefined / null):
  std::vector<at::Tensor> code_vectors_;               // buffers [V_m, d_m], standardized per dimension
  std::vector<torch::nn::Linear> code_in_, code_out_;  // d_m -> D into the table; D -> d_m for the head
  std::vector<at::Tensor> modality_embedding_;         // [D] each
  std::vector<at::Tensor> posemb_;                     // buffers [n_m, D]
  at::Tensor mask_token_;
  at::Tensor register_tokens_;  // [R, D], undefined without registers
  torch::nn::ModuleList encoder_, decoder_;
  std::vector<EncoderBlock> encoder_blocks_;
  std::vector<DecoderBlock> decoder_blocks_;
  Fp32LayerNorm encoder_norm_{nullptr}, decoder_norm_{nullptr};
  torch::nn::Linear context_proj_{nullptr};
};
TORCH_MODULE(EgoM2P);

/// Matmul FLOPs of one training step (forward + backward = 3x forward, 2 FLOPs per multiply-add)
/// on `batch` samples padded to the budgets n_in / n_tgt (padding is computed too), with
/// `targets[m]` target tokens of modality m in the whole batch (the heads run only there).
double egom2p_training_flops(const EgoM2PConfig& config, const std::vector<int64_t>& vocab_sizes, int64_t batch,
                             int64_t n_in, int64_t n_tgt, const std::vector<int64_t>& targets);

/// The parameter count the architecture implies (design.md §8), for the tests and the printout.
/// `code_dims[m]` > 0: modality m has code vectors of that size (model.code_embeddings).
int64_t egom2p_parameter_formula(const EgoM2PConfig& config, const std::vector<int64_t>& vocab_sizes,
                                 const std::vector<int64_t>& code_dims = {});

}  // namespace egom2p::models
