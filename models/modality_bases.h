#pragma once
// Reusable halves of modality plugins: the config, layout and positional embedding of a video
// modality tokenized by the video tokenizer, and of a stream modality tokenized by the
// Transformer VQ-VAE. A plugin derives, names itself and adds its clip I/O and metrics.

#include "framework/modality/modality.h"
#include "models/tokenizer_configs.h"

#include <memory>

#include <string>
#include <vector>

namespace egom2p::models {

class SequenceVqVae;
class SignalCoding;

/// Video clip: frames x channels x H x W; profile tiny 64x64, base 256x256 (design.md §1.1).
class VideoModalityBase : public Modality {
 public:
  explicit VideoModalityBase(int64_t channels) : channels_(channels) {}

  ModalityKind kind() const override { return ModalityKind::kVideo; }
  void set_profile(Profile profile) override;
  void visit_config(ConfigVisitor& v) override;
  SignalShape signal() const override;
  TokenLayout layout() const override;
  at::Tensor posemb(int64_t dim) const override;  // 3D sin-cos over the latent grid
  /// The discrete video tokenizer (design.md §5.2), or the configured TorchScript pair.
  std::shared_ptr<Tokenizer> make_tokenizer() const override;
  const VideoTokenizerConfig& tokenizer_config() const { return tokenizer_; }

 protected:
  int64_t channels_;
  VideoFormat format_;
  VideoTokenizerConfig tokenizer_;
};

/// Stream clip: 60 samples x channels at 30 FPS -> 30 tokens of 256 codes (design.md §5.1).
class SequenceModalityBase : public Modality {
 public:
  explicit SequenceModalityBase(int64_t channels) : channels_(channels) {}

  ModalityKind kind() const override { return ModalityKind::kSequence; }
  void set_profile(Profile profile) override;
  void visit_config(ConfigVisitor& v) override;
  SignalShape signal() const override;
  TokenLayout layout() const override;
  at::Tensor posemb(int64_t dim) const override;  // 1D sin-cos over the tokens

  /// The Transformer VQ-VAE of this stream under the current config (design.md §5.1).
  std::shared_ptr<Tokenizer> make_tokenizer() const override;
  std::shared_ptr<SequenceVqVae> make_vqvae() const;
  const SequenceTokenizerConfig& tokenizer_config() const { return tokenizer_; }

  /// Curation of a sample stream of the recording named like the modality, with as many
  /// channels: resampled linearly to the clip's times over gaps up to max_gap_s.
  std::unique_ptr<StreamCurator> curator(const CurationContext& context) const override;
  /// A clip's sample times from `start` (s): start + k / fps.
  std::vector<double> clip_times(double start) const;

  /// MSE over the valid frames of every channel (mean over channels), averaged over the clips,
  /// and its root: what a stream plugin without metrics of its own is scored by.
  std::map<std::string, double> metrics(const ClipSignal& prediction, const ClipSignal& ground_truth) const override;
  /// The clip's own mean: every frame at the mean of its valid frames.
  std::vector<std::pair<std::string, ClipSignal>> baselines(const ClipSignal& ground_truth) const override;

  /// Generic stream file `<name>.csv` (header t,<csv_columns()>[,valid]): values [frames,
  /// channels], valid [frames]; invalid rows read as 0 where the file has NaN.
  ClipSignal read(const Clip& clip) const override;
  void write(ClipWriter& clip, const ClipSignal& signal) const override;

 protected:
  /// Value columns of the stream file; default c0, c1, ...
  virtual std::vector<std::string> csv_columns() const;
  /// Whether the file carries a `valid` column.
  virtual bool csv_has_valid() const { return false; }
  /// Whether the tokenizer's reconstruction loss counts valid entries only (gaze).
  virtual bool masked_reconstruction() const { return false; }
  /// What the tokenizer codes when not the signal as it is (the camera's motion); null: the signal.
  virtual std::shared_ptr<const SignalCoding> tokenizer_coding() const { return nullptr; }

  int64_t channels_;
  StreamFormat format_;
  SequenceTokenizerConfig tokenizer_;
  double max_gap_s_ = 0.2;  // longest gap in a recorded stream that curation interpolates over
};

}  // namespace egom2p::models
