// What a model that ignores its inputs reaches on a token database: the yardsticks printed
// beside the validation loss of pretraining.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "framework/modality.h"

namespace egom2p {

class TokenSource;

/// Cross-entropies (nats) on the validation tokens of one modality:
/// - `unigram`: each code predicted by its frequency in the training split (add-one smoothed);
/// - `per_position`: by its frequency at that token position in the training split, smoothed
///   toward the unigram with the weight of one codebook's worth of counts.
/// A model that has learned only where codes tend to sit reaches `per_position`; going below it
/// takes reading the inputs. NaN where a split has no tokens of the modality.
struct TokenBaseline {
  double unigram = NAN, per_position = NAN;
};

/// Per modality of `layouts` (the sources' modality order). At most `max_clips` clips per
/// dataset are counted, evenly spaced, so a paper-scale database is not read in full.
std::vector<TokenBaseline> token_baselines(const TokenSource& train, const TokenSource& val,
                                           const std::vector<TokenLayout>& layouts, int64_t max_clips = 4096);

}  // namespace egom2p
