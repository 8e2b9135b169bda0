#pragma once
// Any-to-any inference (design.md §10; 4M's generate.py, EgoM2P's Alg. "Inference"): a target
// modality's n tokens are decoded over s steps in random order (ROAR); each step runs the model
// conditioned on the given modalities and, with guidance w != 1, unconditioned (the conditioning
// modalities masked out) in the same batch, combines the logits as l_u + w (l_c - l_u), and
// samples with temperature, top-k and top-p. Decoded tokens join the encoder input.

#include "framework/tokens/sample_stream.h"
#include "models/egom2p_model.h"

#include <ATen/core/Generator.h>

#include <cstdint>
#include <string>
#include <vector>

namespace egom2p::models {

struct GenerationOptions {
  int64_t steps = 1;                // 1 for gaze / cam, 3-6 for video (Ego's evaluation)
  std::string schedule = "linear";  // tokens per step: linear | cosine
  double cfg = 2.0;                 // w: 1 = no guidance (and no unconditional pass)
  double temperature = 0.01;
  std::string temperature_schedule = "constant";  // constant | linear (T (1 - k / s) at step k)
  double top_p = 0.8;                             // 1 = off
  int64_t top_k = 0;                              // 0 = off
  uint64_t seed = 0;
  // egom2p: one shuffled order per clip, draws from the generator's own stream. official: the
  // official GenerationSampler's (egom2p/models/generate.py): step sizes largest first, and at
  // step k torch's CPU generator seeded with seed + k draws the step's positions (rand) and then
  // its codes (multinomial, after the official top-p), one clip at a time, so that a fp32 CPU
  // decode gives the official generate()'s tokens.
  std::string sampling = "egom2p";
};

/// The official top-p (4M): in the descending order, an entry is dropped once the probability
/// mass up to the entry before it exceeds p; the first entry is always kept.
at::Tensor official_top_p_filter(const at::Tensor& logits, double p);

/// Tokens decoded at each of `steps` steps, summing to n. linear: diff(linspace(0, n, s + 1))
/// (integer parts); cosine: n (1 - cos(pi/2 * k / s)) likewise, more tokens late. UsageError
/// for an unknown kind or steps outside [1, n].
std::vector<int64_t> decoding_schedule(int64_t n, int64_t steps, const std::string& kind);

/// Classifier-free guidance on logits: l_u + w (l_c - l_u).
at::Tensor guided_logits(const at::Tensor& conditional, const at::Tensor& unconditional, double w);
/// Keeps the most probable entries of each row whose probabilities first reach p (the entry
/// that crosses p included); the rest become -inf. p >= 1: unchanged.
at::Tensor top_p_filter(const at::Tensor& logits, double p);
/// Keeps the k largest entries of each row (k <= 0: unchanged).
at::Tensor top_k_filter(const at::Tensor& logits, int64_t k);
/// One code per row: argmax at temperature 0, else a draw from softmax(logits / T).
at::Tensor sample_codes(const at::Tensor& logits, double temperature, at::Generator& gen);

/// The options of draws that are averaged (Generator::generate_samples): `temperature`, no top-p
/// or top-k, since a mean over the model's distribution needs its tails.
GenerationOptions averaged_draw_options(GenerationOptions options, double temperature);

/// Per clip: per modality its tokens (undefined = absent / not conditioning).
using ClipTokens = std::vector<at::Tensor>;

/// A modality decoded on the way to the target, and how.
struct ChainStep {
  int64_t modality = 0;
  GenerationOptions options;
};

class Generator {
 public:
  explicit Generator(EgoM2P model) : model_(std::move(model)) {}

  /// Decodes `target` for every clip of `conditions` (its entry for `target` is ignored).
  /// -> [clips, n_target] int64 codes. Same seed, same result.
  at::Tensor generate(const std::vector<ClipTokens>& conditions, int64_t target, const GenerationOptions& options);

  /// `samples` independent decodes of every clip, in one batch: -> [samples, clips, n_target].
  /// Each draw has its own random order and sampling noise; in a one-step decode the draws of a
  /// clip share one forward pass. samples = 1 equals generate_via(). The mean of the draws'
  /// decoded signals estimates the posterior mean, which squared errors reward; a single
  /// low-temperature decode picks a mode instead.
  /// The modalities on the way (`via`) are decoded `via_samples` times per clip (0: `samples`
  /// times, each draw its own chain), each of those shared by samples / via_samples draws of the
  /// target (draw s of the target saw chain s % via_samples). A chain through a video modality
  /// costs a multi-step video decode per chain, which is why it can be shared.
  at::Tensor generate_samples(const std::vector<ClipTokens>& conditions, int64_t target,
                              const GenerationOptions& options, int64_t samples, const std::vector<ChainStep>& via = {},
                              int64_t via_samples = 0);

  /// Chained generation (4M): decodes each modality of `via` in order, each finished one joining
  /// the conditions of the next, then `target`; -> the target's codes [clips, n_target]. With
  /// guidance, the unconditional passes mask the decoded modalities too (they are conditions).
  at::Tensor generate_via(std::vector<ClipTokens> conditions, const std::vector<ChainStep>& via, int64_t target,
                          const GenerationOptions& options);

  /// Mean cross-entropy (nats per token) of the ground-truth `truth` [clips, n] of `target`, all
  /// positions predicted at once from the conditions (none when `unconditional`): how much the
  /// model's prediction gains from its conditions, free of decoding settings.
  double target_cross_entropy(const std::vector<ClipTokens>& conditions, int64_t target, const at::Tensor& truth,
                              bool unconditional);

  /// The batch of one step: per clip, the conditioning tokens (none when `unconditional`) and the
  /// target's decoded positions as inputs, `chosen` positions as targets.
  TokenBatch step_batch(const std::vector<ClipTokens>& conditions, int64_t target, const at::Tensor& tokens,
                        const std::vector<std::vector<int64_t>>& decoded,
                        const std::vector<std::vector<int64_t>>& chosen, bool unconditional) const;

  /// The positions the last generate() decoded: [step][clip] -> positions.
  const std::vector<std::vector<std::vector<int64_t>>>& last_steps() const { return last_steps_; }
  /// The conditional logits of the last decode's first step, [clips, n_1, V] fp32, rows in the
  /// order of last_steps()[0] (before guidance, filtering and temperature).
  const at::Tensor& first_step_logits() const { return first_step_logits_; }

 private:
  /// `draws` decodes of every clip: -> [draws * clips, n], draw s of clip c in row s * clips + c.
  at::Tensor decode(const std::vector<ClipTokens>& conditions, int64_t target, const GenerationOptions& options,
                    int64_t draws);
  /// The steps of `via` decoded `via_draws` times per clip, then `target_draws` draws of the
  /// target per chain: -> [target_draws * via_draws * clips, n].
  at::Tensor chain(std::vector<ClipTokens> conditions, const std::vector<ChainStep>& via, int64_t target,
                   const GenerationOptions& options, int64_t via_draws, int64_t target_draws);
  static std::vector<ClipTokens> repeated(const std::vector<ClipTokens>& conditions, int64_t times);
  /// The positions each clip decodes at step k (official sampling: drawn with `gens`, which the
  /// step's codes are drawn with next).
  std::vector<std::vector<int64_t>> step_positions(const GenerationOptions& options, int64_t k, int64_t take,
                                                   int64_t done, const std::vector<std::vector<int64_t>>& order,
                                                   const std::vector<std::vector<int64_t>>& decoded, int64_t n,
                                                   std::vector<at::Generator>& gens) const;

  EgoM2P model_;
  std::vector<std::vector<std::vector<int64_t>>> last_steps_;
  at::Tensor first_step_logits_;
};

}  // namespace egom2p::models
