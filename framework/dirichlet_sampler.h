#pragma once
// The multimodal token sampler of DESIGN 7 (4M / EgoM2P masking): per sample, one Dirichlet
// concentration from a mixture, restricted to the modalities the sample has; input and target
// token budgets split across modalities by Dirichlet draws (floor, remainder by the argmax of
// further draws, clamped to each modality's count); one random permutation per modality whose
// first positions are input and the next ones targets, so the two never overlap.

#include "framework/config_visitor.h"
#include "framework/sampler.h"

#include <cstdint>
#include <random>
#include <vector>

namespace egom2p {

/// `sampler:` — budgets and the Dirichlet mixture.
struct SamplerConfig {
  int64_t input_budget = 256;   // tokens the encoder sees per sample (paper: 2048)
  int64_t target_budget = 256;  // tokens the decoder predicts per sample (paper: 2048)
  std::vector<double> alphas{0.01, 0.1, 1.0, 10.0};  // symmetric concentrations of the mixture
  std::vector<double> alpha_weights;                  // their probabilities; empty = uniform
  std::string dataset_weighting = "size";            // size | uniform | log_size
  void visit(ConfigVisitor& v);
};

/// Tokens per modality of one split; sums to at most the budget, each entry at most its count.
using Budget = std::vector<int64_t>;

class DirichletSampler final : public Sampler {
 public:
  explicit DirichletSampler(const SamplerConfig& config);

  std::vector<ModalitySelection> sample(const std::vector<int64_t>& num_tokens, std::mt19937_64& rng) const override;

  /// The two budgets alone (steps 2-3 of DESIGN 7): {input, target} per modality.
  std::pair<Budget, Budget> budgets(const std::vector<int64_t>& num_tokens, std::mt19937_64& rng) const;

  /// A draw of a symmetric Dirichlet(alpha) over `k` entries, computed in log space so that small
  /// concentrations (0.01) do not underflow to all zeros.
  static std::vector<double> dirichlet(double alpha, int64_t k, std::mt19937_64& rng);

  const SamplerConfig& config() const { return config_; }

 private:
  /// floor(share * budget), the remainder one token at a time to the argmax of a fresh draw,
  /// then clamped to `room`.
  Budget split(int64_t budget, double alpha, const std::vector<int64_t>& room, std::mt19937_64& rng) const;

  SamplerConfig config_;
  std::discrete_distribution<size_t> pick_alpha_;
};

/// The probability of drawing each dataset (DESIGN 7 item 1) from their sizes: proportional to
/// the size, uniform, or proportional to log(1 + size). Empty datasets are never drawn.
std::vector<double> dataset_probabilities(const std::vector<int64_t>& sizes, const std::string& weighting);

}  // namespace egom2p
