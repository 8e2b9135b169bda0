#pragma once
// The stream of training samples of design.md §7: a dataset drawn by its weighting, a clip of it
// uniformly, the Dirichlet token selection; collated into fixed-size padded batches. Sample k is
// a pure function of (seed, k), so rank r of W taking samples r, r + W, ... sees exactly its
// share of the one global stream (2 ranks x batch B = 1 process x batch 2B), and a resumed run
// continues where it stopped. A background loader keeps batches ready.

#include "framework/tokens/dataset_mixture.h"
#include "framework/tokens/dirichlet_sampler.h"

#include <ATen/core/Tensor.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace egom2p {

/// What the stream draws from (the token database, or tokens in memory).
class TokenSource {
 public:
  virtual ~TokenSource() = default;
  virtual int64_t num_modalities() const = 0;
  /// Clips per dataset.
  virtual std::vector<int64_t> dataset_sizes() const = 0;
  /// Tokens of one clip: per modality [n] int64, undefined where the clip lacks the modality.
  virtual std::vector<at::Tensor> tokens(int64_t dataset, int64_t clip) const = 0;
};

struct TokenSample {
  int64_t dataset = 0, clip = 0;
  std::vector<at::Tensor> tokens;            // per modality (undefined = missing)
  std::vector<ModalitySelection> selection;  // per modality
};

/// Fixed-size batch: inputs first, then padding (mask false, token 0, modality -1).
struct TokenBatch {
  at::Tensor input_tokens, input_modality, input_position, input_mask;      // [B, input_budget]
  at::Tensor target_tokens, target_modality, target_position, target_mask;  // [B, target_budget]
  at::Tensor present;                                                       // [B, M] bool: the clip has the modality
  at::Tensor dataset;                                                       // [B] int64
};

/// Per sample: its selected input tokens (modality order, then the selection's order) and
/// targets, padded to the budgets. UsageError when a selection exceeds a budget.
TokenBatch collate(const std::vector<TokenSample>& samples, int64_t input_budget, int64_t target_budget,
                   int64_t num_modalities);

class SampleStream {
 public:
  /// `dataset_names` (the source's order) are needed only for the sampler's per-dataset keys
  /// (dataset_mixture.h).
  SampleStream(const TokenSource& source, const DirichletSampler& sampler, uint64_t seed,
               const std::vector<std::string>& dataset_names = {});

  TokenSample sample(int64_t k) const;
  /// The batch of `rank` of `world` at `step`: samples step * B * W + j * W + rank, j < B.
  TokenBatch batch(int64_t step, int64_t batch_size, int64_t rank = 0, int64_t world = 1) const;
  const std::vector<double>& dataset_probabilities() const { return mixture_.probabilities; }

 private:
  const TokenSource& source_;
  const DirichletSampler& sampler_;
  uint64_t seed_;
  std::vector<int64_t> sizes_;
  DatasetMixture mixture_;
};

/// Builds the batches of steps first_step, first_step + 1, ... on a background thread, at most
/// `depth` ahead. next() returns them in order; an error on the thread is rethrown there.
class BatchLoader {
 public:
  BatchLoader(const SampleStream& stream, int64_t batch_size, int64_t rank, int64_t world, int64_t first_step,
              int64_t depth = 4);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;
  TokenBatch next();

 private:
  void run();

  const SampleStream& stream_;
  int64_t batch_size_, rank_, world_, step_, depth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<TokenBatch> ready_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace egom2p
