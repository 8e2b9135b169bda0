// What a model that ignores its inputs reaches on a token database: the yardsticks printed
// beside the validation loss of pretraining, and beside the benchmark's target_ce.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "framework/modality/modality.h"

namespace at {
class Tensor;
}

namespace egom2p {

class TokenSource;

/// Cross-entropies (nats, the mean over tokens) of one modality's tokens:
/// - `unigram`: each code predicted by its frequency in the training split (add-one smoothed);
/// - `per_position`: by its frequency at that token position in the training split, smoothed
///   toward the unigram with the weight of one codebook's worth of counts.
/// A model that has learned only where codes tend to sit reaches `per_position`; going below it
/// takes reading the inputs. NaN where a split has no tokens of the modality.
struct TokenBaseline {
  double unigram = NAN, per_position = NAN;
};

/// The two code priors of a training split, per modality of `layouts` (the source's modality
/// order). At most `max_clips` clips per dataset are counted, evenly spaced, so a paper-scale
/// database is not read in full.
class TokenPriors {
 public:
  TokenPriors(const TokenSource& train, const std::vector<TokenLayout>& layouts, int64_t max_clips = 4096);

  /// The priors' cross-entropies of modality `m`'s tokens `tokens` ([..., tokens per clip], in
  /// the layout's order). UsageError when the last dimension is not the layout's token count.
  TokenBaseline cross_entropy(size_t m, const at::Tensor& tokens) const;

 private:
  struct Counts;
  std::shared_ptr<const std::vector<Counts>> counts_;  // per modality
};

/// The priors of `train` scored on every counted clip of `val`.
std::vector<TokenBaseline> token_baselines(const TokenSource& train, const TokenSource& val,
                                           const std::vector<TokenLayout>& layouts, int64_t max_clips = 4096);

}  // namespace egom2p
