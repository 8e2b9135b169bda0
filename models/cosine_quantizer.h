#pragma once
// Cosine-similarity vector quantizer with an EMA codebook (design.md §5.1; 4M/EgoM2P's
// CosineSimCodebook): codes are compared by cosine similarity, updated by an exponential moving
// average of the l2-normalized latents assigned to them, and codes whose EMA usage falls below
// a threshold are replaced by latents of the batch. Gradients pass straight through.

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

namespace egom2p::models {

struct CosineQuantizerOptions {
  int64_t codebook_size = 256;
  int64_t dim = 32;
  double decay = 0.99;          // EMA of the codes and of their usage
  double dead_threshold = 2.0;  // EMA usage below this: the code is replaced
  double beta = 1.0;            // commitment weight
  // Codes are the codebook's rows as they are (the official quantizer's F.embedding(ids, embed)),
  // not l2-normalized: an EMA of unit vectors is slightly shorter than 1.
  bool raw_codes = false;
};

struct QuantizerOutput {
  at::Tensor quantized;        // [..., dim]: z + sg[q - z] (straight-through)
  at::Tensor indices;          // [...] int64
  at::Tensor commitment;       // scalar: beta * MSE(sg[q], z)
  int64_t codes_replaced = 0;  // dead codes re-seeded in this call (training only)
  double perplexity = 0;       // exp(entropy) of this batch's code histogram
  double usage = 0;            // fraction of codes used in this batch
};

class CosineQuantizerImpl : public torch::nn::Module {
 public:
  explicit CosineQuantizerImpl(const CosineQuantizerOptions& options = {});

  /// z: [..., dim], the sample first. In training mode (and unless set_update_codebook(false)),
  /// updates the codebook (EMA) and replaces dead codes; in a data-parallel run (collectives())
  /// both use the global batch, so that W ranks update the codebook exactly as one process with
  /// all their samples would.
  QuantizerOutput forward(const at::Tensor& z);
  /// The l2-normalized codes of `indices` ([...] -> [..., dim]); the rows as they are with raw_codes.
  at::Tensor lookup(const at::Tensor& indices) const;
  /// argmax_k cos(z, E_k) without touching the codebook.
  at::Tensor assign(const at::Tensor& z) const;

  const CosineQuantizerOptions& options() const { return options_; }
  at::Tensor codebook() const { return embed_; }             // [K, dim] (EMA state, not normalized)
  at::Tensor cluster_size() const { return cluster_size_; }  // [K] EMA usage
  /// Codes whose EMA usage is at least the dead threshold.
  double live_fraction() const;
  /// Whether training steps update the codebook: the EMA and dead-code re-seeding (default on).
  /// Off, the codebook is frozen and training fits the encoder and decoder to it. Off late in
  /// training: a code that moves (or is re-seeded) when the learning rate is nearly 0 is one the
  /// decoder has no steps left to follow.
  void set_update_codebook(bool on) { update_codebook_ = on; }
  bool updates_codebook() const { return update_codebook_; }

 private:
  /// One EMA step from the latents `flat` (already l2-normalized) assigned to `idx`.
  void ema_update(const at::Tensor& flat, const at::Tensor& idx);
  /// Dead codes <- random latents of the (global) batch; `flat` holds `batch` samples' latents,
  /// sample-major. Returns how many.
  int64_t replace_dead(const at::Tensor& flat, int64_t batch);

  CosineQuantizerOptions options_;
  at::Tensor embed_;         // buffer [K, dim]
  at::Tensor cluster_size_;  // buffer [K]
  bool update_codebook_ = true;
};
TORCH_MODULE(CosineQuantizer);

}  // namespace egom2p::models
