#pragma once
// The one training loop (design.md §9) that the tokenizers and the EgoM2P model use: AdamW with
// parameter groups (no weight decay on biases, norms and embeddings), warmup + cosine schedule,
// gradient accumulation and clipping, periodic validation, atomic checkpoints (keep the last K,
// exact resume), a CSV log, a progress bar, and a clean stop on SIGINT / SIGTERM with a final
// checkpoint. Data parallel when collectives() spans several ranks (framework/distributed/distributed.h):
// rank 0's weights are broadcast at the start, gradients are averaged in buckets
// (framework/distributed/gradient_reducer.h), logged terms are averaged over the ranks, a stop signal seen by
// one rank stops all of them at the same step, and only rank 0 writes logs and checkpoints.

#include "framework/config/config_visitor.h"
#include "framework/training/lr_schedule.h"

#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace egom2p {

/// `train:` keys shared by every trainer.
struct TrainConfig {
  int64_t steps = 1000;      // optimizer steps
  int64_t batch_size = 64;   // per step, across accumulation and ranks
  int64_t accumulation = 1;  // micro-batches per step
  double base_lr = 1e-4;     // lr = base_lr * batch_size / 256 (design.md §9)
  double min_lr = 0;
  int64_t warmup_steps = 0;
  double beta1 = 0.9, beta2 = 0.95;
  double weight_decay = 0.05;
  double clip_grad = 1.0;  // global norm; 0 = off
  int64_t log_every = 10;
  int64_t val_every = 0;  // 0 = only at the end
  int64_t checkpoint_every = 500;
  int64_t keep_checkpoints = 3;
  bool tensorboard = true;  // event files in <run>/tensorboard/
  void visit(ConfigVisitor& v);
  double peak_lr() const { return base_lr * static_cast<double>(batch_size) / 256.0; }
};

/// How gradients are averaged when collectives() spans several ranks (the `distributed:` keys).
struct GradientSync {
  double bucket_mb = 25;
  bool overlap = true;
};

class GradientReducer;  // framework/distributed/gradient_reducer.h

/// The start of a data-parallel run when collectives() spans several ranks: rank 0's parameters
/// and buffers (codebooks, normalization statistics) are broadcast, and the reducer that will
/// average the gradients is returned. Null in a single process.
std::unique_ptr<GradientReducer> join_data_parallel(torch::nn::Module& model, const GradientSync& sync);

/// What one micro-batch's step returns. In a data-parallel run every rank must log the same
/// names (a term a rank lacks: 0), and each term is averaged over the ranks, so a rank returns
/// its share scaled to the global batch (see data_parallel_count in framework/distributed/collectives.h).
struct LossTerms {
  at::Tensor loss;                           // scalar, minimized (logged as "loss")
  std::map<std::string, at::Tensor> logged;  // scalars only logged, e.g. each modality's loss
  double tokens = 0;                         // tokens processed, summed into the progress bar's tokens/s
};
/// Builds micro-batch `micro` of step `step` and returns its loss terms. Must depend only on
/// (step, micro), the rank and the model, so that a resumed run sees the same batches.
using TrainStepFn = std::function<LossTerms(int64_t step, int64_t micro)>;
/// Validation metrics (name -> value), called every val_every steps and at the end.
using ValidateFn = std::function<std::map<std::string, double>(int64_t step)>;

struct TrainResult {
  int64_t steps_done = 0;                    // total steps of the run, including resumed ones
  bool interrupted = false;                  // stopped by SIGINT / SIGTERM (a checkpoint was written)
  std::map<std::string, double> last_train;  // loss terms of the last step
  std::map<std::string, double> last_val;
  double seconds = 0;
  double tokens = 0;  // LossTerms::tokens summed over this run's steps
};

/// A model that declares which parameters weight decay must skip (design.md §9: the model says so;
/// names are not guessed). Mixed into the model's torch::nn::Module class.
class DeclaresNoDecay {
 public:
  virtual ~DeclaresNoDecay() = default;
  virtual std::vector<at::Tensor> no_decay_parameters() const = 0;
};

/// AdamW parameter groups: decay for weights, none for what the model declares (DeclaresNoDecay);
/// for a model that declares nothing, none for biases, norms, embeddings and 1-D parameters.
std::vector<torch::optim::OptimizerParamGroup> parameter_groups(const torch::nn::Module& model, double weight_decay);

class Trainer {
 public:
  /// `run_dir` holds checkpoints/ and train_log.csv.
  Trainer(TrainConfig config, torch::nn::Module& model, std::string run_dir, GradientSync sync = {});
  ~Trainer();

  /// Resumes from the newest complete checkpoint of run_dir (model, optimizer, step, RNG);
  /// returns the step it continues from, or nullopt when there is none.
  std::optional<int64_t> resume();
  /// Trains until config.steps (or a stop signal).
  TrainResult fit(const TrainStepFn& step_fn, const ValidateFn& validate = {}, bool progress = true);
  /// Writes a checkpoint of the current state now.
  void save_checkpoint();
  int64_t step() const { return step_; }
  /// Checkpoint folders, oldest first.
  std::vector<std::string> checkpoints() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t step_ = 0;
};

/// Installs SIGINT/SIGTERM handlers that ask running trainers to stop at the next step
/// (idempotent); `stop_requested()` tells, `clear_stop_request()` resets (tests).
void install_stop_handlers();
bool stop_requested();
void request_stop();
void clear_stop_request();

}  // namespace egom2p
