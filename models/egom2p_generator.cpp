#include "models/egom2p_generator.h"

#include "framework/runtime/error.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace egom2p::models {

std::vector<int64_t> decoding_schedule(int64_t n, int64_t steps, const std::string& kind) {
  EGOM2P_CHECK(steps >= 1 && steps <= std::max<int64_t>(n, 1), UsageError,
               "decoding steps {}: must be in [1, {}] (the target's tokens)", steps, n);
  EGOM2P_CHECK(kind == "linear" || kind == "cosine", UsageError, "decoding schedule '{}': linear or cosine", kind);
  std::vector<int64_t> cumulative(static_cast<size_t>(steps) + 1, 0);
  for (int64_t k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(steps);
    const double share = kind == "linear" ? f : 1.0 - std::cos(M_PI / 2 * f);
    cumulative[static_cast<size_t>(k)] = static_cast<int64_t>(std::floor(share * static_cast<double>(n) + 1e-9));
  }
  cumulative.back() = n;
  std::vector<int64_t> per_step;
  for (int64_t k = 0; k < steps; ++k)
    per_step.push_back(cumulative[static_cast<size_t>(k) + 1] - cumulative[static_cast<size_t>(k)]);
  // A step of zero tokens (cosine, few tokens) would be wasted: take one from the largest step.
  for (auto& v : per_step)
    if (v == 0) {
      auto big = std::max_element(per_step.begin(), per_step.end());
      --*big;
      v = 1;
    }
  return per_step;
}

GenerationOptions averaged_draw_options(GenerationOptions options, double temperature) {
  options.temperature = temperature, options.top_p = 1.0, options.top_k = 0;
  return options;
}

at::Tensor guided_logits(const at::Tensor& conditional, const at::Tensor& unconditional, double w) {
  return unconditional + w * (conditional - unconditional);
}

at::Tensor top_k_filter(const at::Tensor& logits, int64_t k) {
  if (k <= 0 || k >= logits.size(-1)) return logits;
  const at::Tensor kth = std::get<0>(logits.topk(k, -1)).narrow(-1, k - 1, 1);
  return logits.masked_fill(logits < kth, -std::numeric_limits<float>::infinity());
}

at::Tensor top_p_filter(const at::Tensor& logits, double p) {
  if (p >= 1.0) return logits;
  const auto [sorted, order] = logits.sort(-1, /*descending=*/true);
  const at::Tensor probs = at::softmax(sorted.to(at::kFloat), -1);
  // Mass strictly before each entry: an entry is kept while that is below p, so the entry that
  // crosses p is the last one kept.
  const at::Tensor before = probs.cumsum(-1) - probs;
  const at::Tensor drop_sorted = before >= p;
  const at::Tensor drop = at::zeros_like(drop_sorted).scatter(-1, order, drop_sorted);
  return logits.masked_fill(drop, -std::numeric_limits<float>::infinity());
}

at::Tensor official_top_p_filter(const at::Tensor& logits, double p) {
  if (p <= 0.0) return logits;
  const auto [sorted, order] = logits.sort(-1, /*descending=*/true);
  const at::Tensor cumulative = at::softmax(sorted, -1).cumsum(-1);
  at::Tensor drop_sorted = cumulative > p;
  drop_sorted.narrow(-1, 1, drop_sorted.size(-1) - 1)
      .copy_(drop_sorted.narrow(-1, 0, drop_sorted.size(-1) - 1).clone());
  drop_sorted.narrow(-1, 0, 1).fill_(false);
  const at::Tensor drop = drop_sorted.gather(-1, order.argsort(int64_t{-1}));
  return logits.masked_fill(drop, -std::numeric_limits<float>::infinity());
}

at::Tensor sample_codes(const at::Tensor& logits, double temperature, at::Generator& gen) {
  if (temperature <= 0) return logits.argmax(-1);
  const at::Tensor probs = at::softmax(logits.to(at::kFloat) / temperature, -1);
  return at::multinomial(probs, 1, false, gen).squeeze(-1);
}

TokenBatch Generator::step_batch(const std::vector<ClipTokens>& conditions, int64_t target, const at::Tensor& tokens,
                                 const std::vector<std::vector<int64_t>>& decoded,
                                 const std::vector<std::vector<int64_t>>& chosen, bool unconditional) const {
  const int64_t num_mod = static_cast<int64_t>(model_->modalities().size());
  std::vector<TokenSample> samples;
  int64_t in_budget = 1, tgt_budget = 1;
  for (size_t c = 0; c < conditions.size(); ++c) {
    TokenSample s;
    s.tokens.resize(static_cast<size_t>(num_mod));
    s.selection.resize(static_cast<size_t>(num_mod));
    int64_t n_in = 0;
    for (int64_t m = 0; m < num_mod; ++m) {
      if (m == target || unconditional || !conditions[c][static_cast<size_t>(m)].defined()) continue;
      s.tokens[static_cast<size_t>(m)] = conditions[c][static_cast<size_t>(m)];
      auto& in = s.selection[static_cast<size_t>(m)].input;
      in.resize(static_cast<size_t>(s.tokens[static_cast<size_t>(m)].numel()));
      std::iota(in.begin(), in.end(), 0);
      n_in += static_cast<int64_t>(in.size());
    }
    s.tokens[static_cast<size_t>(target)] = tokens[static_cast<int64_t>(c)];
    s.selection[static_cast<size_t>(target)] = {decoded[c], chosen[c]};
    n_in += static_cast<int64_t>(decoded[c].size());
    in_budget = std::max(in_budget, n_in);
    tgt_budget = std::max(tgt_budget, static_cast<int64_t>(chosen[c].size()));
    samples.push_back(std::move(s));
  }
  return collate(samples, in_budget, tgt_budget, num_mod);
}

double Generator::target_cross_entropy(const std::vector<ClipTokens>& conditions, int64_t target,
                                       const at::Tensor& truth, bool unconditional) {
  torch::NoGradGuard no_grad;
  model_->eval();
  const int64_t clips = static_cast<int64_t>(conditions.size()), n = truth.size(1);
  TORCH_CHECK(truth.dim() == 2 && truth.size(0) == clips, "target_cross_entropy: truth is ", truth.sizes(), " for ",
              clips, " clips");
  std::vector<int64_t> all(static_cast<size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  const std::vector<std::vector<int64_t>> none(static_cast<size_t>(clips)), every(static_cast<size_t>(clips), all);
  const auto out = model_->forward(step_batch(conditions, target, truth.to(at::kLong), none, every, unconditional));
  return out.loss.item<double>();
}

at::Tensor Generator::generate(const std::vector<ClipTokens>& conditions, int64_t target,
                               const GenerationOptions& options) {
  return decode(conditions, target, options, 1);
}

std::vector<ClipTokens> Generator::repeated(const std::vector<ClipTokens>& conditions, int64_t times) {
  std::vector<ClipTokens> out;
  out.reserve(conditions.size() * static_cast<size_t>(times));
  for (int64_t s = 0; s < times; ++s) out.insert(out.end(), conditions.begin(), conditions.end());
  return out;
}

at::Tensor Generator::decode(const std::vector<ClipTokens>& conditions, int64_t target,
                             const GenerationOptions& options, int64_t draws) {
  EGOM2P_CHECK(draws >= 1, UsageError, "decoding samples {}: must be at least 1", draws);
  // Over several steps each draw sees its own decoded tokens: decode the repeated clips. In one
  // step every draw of a clip runs the same forward pass: run it once, sample `draws` times.
  if (draws > 1 && options.steps > 1) return decode(repeated(conditions, draws), target, options, 1);
  torch::NoGradGuard no_grad;
  model_->eval();
  const auto& spec = model_->modalities().at(static_cast<size_t>(target));
  const int64_t n = spec.posemb.size(0), clips = static_cast<int64_t>(conditions.size());
  EGOM2P_CHECK(options.sampling == "egom2p" || options.sampling == "official", UsageError,
               "sampling '{}': egom2p or official", options.sampling);
  const bool official = options.sampling == "official";
  EGOM2P_CHECK(!official || draws == 1, UsageError,
               "official sampling decodes one draw per clip (the official sampler's); {} draws need sampling egom2p",
               draws);
  std::vector<int64_t> per_step = decoding_schedule(n, options.steps, options.schedule);
  if (official) std::sort(per_step.rbegin(), per_step.rend());  // generate.py: the largest steps first
  at::Tensor tokens = at::zeros({draws * clips, n}, at::kLong);
  std::mt19937_64 order_rng(options.seed);
  at::Generator gen = at::detail::createCPUGenerator(options.seed ^ 0x5DEECE66Dull);
  // ROAR: one random order of the positions per clip, decoded front to back.
  std::vector<std::vector<int64_t>> order(static_cast<size_t>(clips), std::vector<int64_t>(static_cast<size_t>(n)));
  for (auto& o : order) {
    std::iota(o.begin(), o.end(), 0);
    std::shuffle(o.begin(), o.end(), order_rng);
  }
  std::vector<std::vector<int64_t>> decoded(static_cast<size_t>(clips));
  const bool guided = options.cfg != 1.0;
  last_steps_.clear();
  int64_t done = 0;
  for (int64_t k = 0; k < options.steps; ++k) {
    const int64_t take = per_step[static_cast<size_t>(k)];
    std::vector<at::Generator> step_gens;
    const std::vector<std::vector<int64_t>> chosen =
        step_positions(options, k, take, done, order, decoded, n, step_gens);
    last_steps_.push_back(chosen);
    const TokenBatch batch = step_batch(conditions, target, tokens, decoded, chosen, false);
    at::Tensor logits =
        model_->forward(batch).logits[static_cast<size_t>(target)].to(at::kFloat).view({clips, take, -1});
    if (k == 0) first_step_logits_ = logits.clone();
    if (guided) {  // the unconditional pass: the target's decoded tokens alone as inputs
      const TokenBatch u = step_batch(conditions, target, tokens, decoded, chosen, true);
      const at::Tensor lu =
          model_->forward(u).logits[static_cast<size_t>(target)].to(at::kFloat).view({clips, take, -1});
      logits = guided_logits(logits, lu, options.cfg);
    }
    const double t = options.temperature_schedule == "linear"
                         ? options.temperature * (1.0 - static_cast<double>(k) / static_cast<double>(options.steps))
                         : options.temperature;
    at::Tensor codes;
    if (official) {  // each clip as the official sampler decodes it alone
      std::vector<at::Tensor> per_clip;
      for (int64_t c = 0; c < clips; ++c)
        per_clip.push_back(sample_codes(official_top_p_filter(top_k_filter(logits[c], options.top_k), options.top_p), t,
                                        step_gens[static_cast<size_t>(c)]));
      codes = at::stack(per_clip);
    } else {
      logits = top_p_filter(top_k_filter(logits.reshape({clips * take, -1}), options.top_k), options.top_p);
      if (draws > 1) logits = logits.repeat({draws, 1});  // draw s of clip c is row s * clips + c
      codes = sample_codes(logits, t, gen).view({draws * clips, take});
    }
    for (int64_t row = 0; row < draws * clips; ++row) {
      const auto c = static_cast<size_t>(row % clips);
      for (int64_t j = 0; j < take; ++j) {
        const int64_t p = chosen[c][static_cast<size_t>(j)];
        tokens[row][p] = codes[row][j];
        if (row < clips) decoded[c].push_back(p);
      }
    }
    done += take;
  }
  return tokens;
}

std::vector<std::vector<int64_t>> Generator::step_positions(const GenerationOptions& options, int64_t k, int64_t take,
                                                            int64_t done,
                                                            const std::vector<std::vector<int64_t>>& order,
                                                            const std::vector<std::vector<int64_t>>& decoded, int64_t n,
                                                            std::vector<at::Generator>& gens) const {
  std::vector<std::vector<int64_t>> chosen(order.size());
  for (size_t c = 0; c < order.size(); ++c) {
    if (options.sampling != "official") {
      chosen[c].assign(order[c].begin() + done, order[c].begin() + done + take);
      continue;
    }
    // generate.py's forward_mask_decoder_roar: argsort(decoded + rand(n) * 1e-6), the first `take`.
    gens.push_back(at::detail::createCPUGenerator(options.seed + static_cast<uint64_t>(k)));
    at::Tensor key = at::zeros({n}, at::kFloat);
    if (!decoded[c].empty()) key.index_fill_(0, at::tensor(decoded[c], at::kLong), 1.0);
    const at::Tensor ids = (key + at::rand({n}, gens.back()) * 1e-6).argsort().narrow(0, 0, take);
    chosen[c].assign(ids.data_ptr<int64_t>(), ids.data_ptr<int64_t>() + take);
  }
  return chosen;
}

at::Tensor Generator::chain(std::vector<ClipTokens> conditions, const std::vector<ChainStep>& via, int64_t target,
                            const GenerationOptions& options, int64_t via_draws, int64_t target_draws) {
  for (const ChainStep& step : via) {
    EGOM2P_CHECK(step.modality != target, UsageError, "chained generation: the target is also a step on the way");
    const at::Tensor codes = decode(conditions, step.modality, step.options, via_draws);
    // From here on each chain is a clip of its own: chain v of clip c in row v * clips + c.
    if (via_draws > 1) conditions = repeated(conditions, via_draws), via_draws = 1;
    for (size_t c = 0; c < conditions.size(); ++c)
      conditions[c][static_cast<size_t>(step.modality)] = codes[static_cast<int64_t>(c)];
  }
  return decode(conditions, target, options, via_draws * target_draws);  // via_draws is 1 after any step
}

at::Tensor Generator::generate_via(std::vector<ClipTokens> conditions, const std::vector<ChainStep>& via,
                                   int64_t target, const GenerationOptions& options) {
  return chain(std::move(conditions), via, target, options, 1, 1);
}

at::Tensor Generator::generate_samples(const std::vector<ClipTokens>& conditions, int64_t target,
                                       const GenerationOptions& options, int64_t samples,
                                       const std::vector<ChainStep>& via, int64_t via_samples) {
  EGOM2P_CHECK(samples >= 1, UsageError, "decoding samples {}: must be at least 1", samples);
  if (via_samples == 0) via_samples = samples;
  EGOM2P_CHECK(via_samples >= 1 && samples % via_samples == 0, UsageError,
               "chained decoding: {} draws of the way for {} draws of the target (expected a divisor of {})",
               via_samples, samples, samples);
  // Row (k * via_samples + v) * clips + c: draw k of chain v of clip c, i.e. draw s = k * via_samples + v.
  const at::Tensor codes = chain(conditions, via, target, options, via_samples, samples / via_samples);
  return codes.view({samples, static_cast<int64_t>(conditions.size()), codes.size(1)});
}

}  // namespace egom2p::models
