#pragma once
// The Tokenizer interface (design.md §3): a torch module that maps a modality's standardized signal
// to discrete tokens and back. Implementations live in models/ (VQ-VAE, video FSQ tokenizer)
// and are built by their modality's plugin.

#include <torch/nn/module.h>

#include <map>
#include <string>
#include <vector>

namespace egom2p {

/// What a tokenizer's own training step returns; `total` is what the optimizer minimizes.
struct TokenizerLoss {
  at::Tensor total;                     // scalar
  at::Tensor reconstruction;            // scalar, detached
  at::Tensor commitment;                // scalar, detached; undefined for quantizers without one (FSQ)
  std::map<std::string, double> stats;  // logged: codebook usage, perplexity, codes replaced
};

class Tokenizer : public torch::nn::Module {
 public:
  ~Tokenizer() override = default;

  /// x: [B, ...signal] standardized signal; mask: validity, same leading shape (or undefined).
  /// Returns [B, num_tokens] int64 codes in [0, codebook_size()).
  virtual at::Tensor encode(const at::Tensor& x, const at::Tensor& mask) = 0;
  /// tokens: [B, num_tokens] int64 -> [B, ...signal].
  virtual at::Tensor decode(const at::Tensor& tokens) = 0;
  virtual int64_t codebook_size() const = 0;
  virtual std::vector<int64_t> grid() const = 0;
  /// The loss of one training batch (reconstruction + quantizer terms).
  virtual TokenizerLoss loss(const at::Tensor& x, const at::Tensor& mask) = 0;
  /// Called once before training from scratch with all training signals [N, ...signal] (and
  /// validity): a tokenizer that standardizes its input fixes its statistics here. Default: none.
  virtual void fit_normalization(const at::Tensor& x, const at::Tensor& mask) {}
  /// Each code's vector in the quantizer's space, what the decoder reads: [codebook_size(), d]
  /// float on the CPU. Codes that are near here decode to similar signals, which a model that
  /// predicts the codes can use (model.code_embeddings). Undefined (the default): no such space.
  virtual at::Tensor code_vectors() { return {}; }
  /// Called before each training step with the fraction of the run's steps done before it, for
  /// behaviour that depends on the phase of training (the stream VQ-VAE freezes its codebook
  /// near the end). A function of the step alone, so a resumed run behaves alike.
  /// Default: none.
  virtual void set_training_progress(double fraction_done) {}
};

}  // namespace egom2p
