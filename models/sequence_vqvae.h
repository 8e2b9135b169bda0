#pragma once
// The Transformer VQ-VAE of the gaze and camera streams (design.md §5.1): Conv1d patching (kernel =
// stride = patch_size: 60 samples -> 30 tokens), fixed 1D sin-cos positions, pre-norm
// transformer blocks, a residual tanh MLP, a 1x1 projection to the code space, the cosine EMA
// quantizer, and a mirrored decoder ending in a linear map back to the channels.

#include "framework/modality/tokenizer.h"
#include "models/cosine_quantizer.h"
#include "models/tokenizer_configs.h"

#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>

#include <memory>

namespace egom2p::models {

/// Pre-norm transformer block: x + attn(ln(x)), x + mlp(ln(x)); GELU, LayerNorm eps 1e-6.
class TransformerBlockImpl : public torch::nn::Module {
 public:
  TransformerBlockImpl(int64_t dim, int64_t heads);
  at::Tensor forward(const at::Tensor& x);

 private:
  int64_t heads_;
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::Linear qkv_{nullptr}, proj_{nullptr}, fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(TransformerBlock);

/// What a stream's VQ-VAE codes when it is not the signal itself (the modality's choice): the
/// encoder sees, and the loss compares, `to_coded(x)`; `decode` returns `from_coded` of the
/// reconstruction. Both map [B, frames, C] to [B, frames, C] and are inverse to each other.
/// The camera's motion coding is one (modalities/cam/cam_motion_coding.h).
class SignalCoding {
 public:
  virtual ~SignalCoding() = default;
  virtual at::Tensor to_coded(const at::Tensor& signal) const = 0;
  virtual at::Tensor from_coded(const at::Tensor& coded) const = 0;
};

struct SequenceVqVaeOptions {
  int64_t channels = 2;  // 2 gaze, 9 camera
  int64_t frames = 60;   // samples per clip
  SequenceTokenizerConfig config;
  double decay = 0.99, dead_threshold = 2.0, beta = 1.0;
  bool masked_loss = false;                    // gaze: only valid entries count
  std::shared_ptr<const SignalCoding> coding;  // null: the signal is coded as it is
};

class SequenceVqVae final : public Tokenizer {
 public:
  explicit SequenceVqVae(const SequenceVqVaeOptions& options);

  at::Tensor encode(const at::Tensor& x, const at::Tensor& mask) override;
  at::Tensor decode(const at::Tensor& tokens) override;
  int64_t codebook_size() const override { return options_.config.codebook_size; }
  at::Tensor code_vectors() override;  // the unit-norm codebook
  std::vector<int64_t> grid() const override { return {num_tokens_}; }
  TokenizerLoss loss(const at::Tensor& x, const at::Tensor& mask) override;
  /// Config `normalize`: the per-channel mean / std of the training signals, as coded (else identity).
  void fit_normalization(const at::Tensor& x, const at::Tensor& mask) override;
  /// The codebook is updated only while fraction_done < config.codebook_updates_until.
  void set_training_progress(double fraction_done) override;

  /// Reconstruction through the quantizer (what training sees).
  struct Forward {
    at::Tensor reconstruction;  // standardized units of the coded signal
    QuantizerOutput quantizer;
  };
  Forward forward(const at::Tensor& x, const at::Tensor& mask);
  CosineQuantizer& quantizer() { return quantizer_; }
  /// Per-channel standardization (config `normalize`): the encoder sees (x - mean) / std and the
  /// decoder's output is mapped back. Buffers, so they travel with the weights. Identity until set.
  void set_normalization(const at::Tensor& mean, const at::Tensor& std);
  /// Per-channel mean and std of `x` [B, frames, C] over the entries `mask` [B, frames] marks
  /// valid (all when undefined); std floored so a constant channel does not blow up.
  static std::pair<at::Tensor, at::Tensor> channel_statistics(const at::Tensor& x, const at::Tensor& mask);
  const SequenceVqVaeOptions& options() const { return options_; }

 private:
  at::Tensor latents(const at::Tensor& x, const at::Tensor& mask);  // [B, tokens, code_dim]
  at::Tensor reconstruct_standardized(const at::Tensor& codes);     // [B, tokens, code_dim] -> [B, frames, C]
  at::Tensor standardize(const at::Tensor& x) const { return (x - mean_) / std_; }
  at::Tensor coded(const at::Tensor& x) const { return options_.coding ? options_.coding->to_coded(x) : x; }
  /// A standardized reconstruction of the coded signal -> the signal (decode's output).
  at::Tensor signal_of(const at::Tensor& standardized) const {
    const at::Tensor out = standardized * std_ + mean_;
    return options_.coding ? options_.coding->from_coded(out) : out;
  }

  SequenceVqVaeOptions options_;
  bool official_ = false;  // config.layout official
  int64_t num_tokens_;
  torch::nn::Conv1d patch_{nullptr};
  torch::nn::ModuleList encoder_, decoder_;
  torch::nn::Linear enc_mlp1_{nullptr}, enc_mlp2_{nullptr}, to_code_{nullptr};
  torch::nn::Linear from_code_{nullptr}, dec_mlp1_{nullptr}, dec_mlp2_{nullptr}, to_signal_{nullptr};
  torch::nn::LayerNorm enc_norm_{nullptr}, dec_norm_{nullptr};
  CosineQuantizer quantizer_{nullptr};
  at::Tensor posemb_;      // buffer [tokens, dim]
  at::Tensor mean_, std_;  // buffers [C]: the standardization
};

/// Masked MSE: sum m (y - y^)^2 / sum m (m broadcast over channels); plain MSE without a mask.
/// `global_batch`: normalize by the valid count of the whole data-parallel batch (this rank's
/// share of it, data_parallel_count), so that the ranks' gradients average to the global loss's.
at::Tensor masked_mse(const at::Tensor& prediction, const at::Tensor& target, const at::Tensor& mask,
                      bool global_batch = false);

/// Masked MSE of the frame-to-frame differences (y[t+1] - y[t]); a pair counts when both of its
/// frames are valid.
at::Tensor masked_velocity_mse(const at::Tensor& prediction, const at::Tensor& target, const at::Tensor& mask,
                               bool global_batch = false);

}  // namespace egom2p::models
