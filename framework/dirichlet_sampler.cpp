#include "framework/dirichlet_sampler.h"

#include "framework/config.h"
#include "framework/error.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace egom2p {

void SamplerConfig::visit(ConfigVisitor& v) {
  v.key("input_budget", input_budget, "tokens the encoder sees per sample (paper: 2048)").at_least(1);
  v.key("target_budget", target_budget, "tokens the decoder predicts per sample (paper: 2048)").at_least(1);
  v.key("alphas", alphas, "symmetric Dirichlet concentrations of the budget mixture").non_empty().positive();
  v.key("alpha_weights", alpha_weights, "probability of each concentration; empty = uniform").at_least(0);
  v.key("dataset_weighting", dataset_weighting, "how a sample's dataset is drawn: by size, uniform, or by log size")
      .one_of({"size", "uniform", "log_size"});
  if (v.reading() && !alpha_weights.empty() && alpha_weights.size() != alphas.size())
    v.fail("alpha_weights", fmt::format("{} weights for {} alphas", alpha_weights.size(), alphas.size()));
}

EGOM2P_REGISTER_CONFIG_SECTION(SamplerConfig, "sampler", "multimodal token sampling of pretraining (DESIGN 7)");

DirichletSampler::DirichletSampler(const SamplerConfig& config) : config_(config) {
  EGOM2P_CHECK(!config_.alphas.empty(), UsageError, "sampler.alphas: empty");
  std::vector<double> w = config_.alpha_weights.empty() ? std::vector<double>(config_.alphas.size(), 1.0)
                                                        : config_.alpha_weights;
  EGOM2P_CHECK(w.size() == config_.alphas.size() && std::accumulate(w.begin(), w.end(), 0.0) > 0, UsageError,
               "sampler.alpha_weights: one non-negative weight per alpha, not all zero");
  pick_alpha_ = std::discrete_distribution<size_t>(w.begin(), w.end());
}

std::vector<double> DirichletSampler::dirichlet(double alpha, int64_t k, std::mt19937_64& rng) {
  // Gamma(a) = Gamma(a + 1) * U^(1/a): log g = log Gamma(a + 1) + log(U) / a, then a softmax.
  std::gamma_distribution<double> gamma(alpha + 1.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> logs(static_cast<size_t>(k));
  for (double& l : logs) {
    double u = uniform(rng);
    while (u <= 0) u = uniform(rng);
    l = std::log(gamma(rng)) + std::log(u) / alpha;
  }
  const double top = *std::max_element(logs.begin(), logs.end());
  double sum = 0;
  for (double& l : logs) sum += (l = std::exp(l - top));
  for (double& l : logs) l /= sum;
  return logs;
}

Budget DirichletSampler::split(int64_t budget, double alpha, const std::vector<int64_t>& room,
                               std::mt19937_64& rng) const {
  std::vector<size_t> present;
  for (size_t m = 0; m < room.size(); ++m)
    if (room[m] > 0) present.push_back(m);
  Budget b(room.size(), 0);
  if (present.empty()) return b;
  const std::vector<double> share = dirichlet(alpha, static_cast<int64_t>(present.size()), rng);
  int64_t given = 0;
  for (size_t i = 0; i < present.size(); ++i) {
    b[present[i]] = static_cast<int64_t>(std::floor(share[i] * static_cast<double>(budget)));
    given += b[present[i]];
  }
  for (; given < budget; ++given) {  // the remainder: argmax of a fresh draw per token
    const std::vector<double> d = dirichlet(alpha, static_cast<int64_t>(present.size()), rng);
    ++b[present[static_cast<size_t>(std::max_element(d.begin(), d.end()) - d.begin())]];
  }
  for (size_t m : present) b[m] = std::min(b[m], room[m]);
  return b;
}

std::pair<Budget, Budget> DirichletSampler::budgets(const std::vector<int64_t>& num_tokens, std::mt19937_64& rng) const {
  std::discrete_distribution<size_t> pick = pick_alpha_;  // operator() is non-const: a copy per draw
  const double alpha = config_.alphas[pick(rng)];
  const Budget input = split(config_.input_budget, alpha, num_tokens, rng);
  std::vector<int64_t> left(num_tokens.size());
  for (size_t m = 0; m < left.size(); ++m) left[m] = num_tokens[m] - input[m];
  Budget target = split(config_.target_budget, alpha, left, rng);
  // A modality with every token given to the input keeps no target; one without any input
  // still can be a target (the model predicts it from the others).
  for (size_t m = 0; m < target.size(); ++m)
    if (num_tokens[m] == 0) target[m] = 0;
  return {input, target};
}

std::vector<ModalitySelection> DirichletSampler::sample(const std::vector<int64_t>& num_tokens,
                                                        std::mt19937_64& rng) const {
  for (const int64_t n : num_tokens) EGOM2P_CHECK(n >= 0, UsageError, "sampler: negative token count {}", n);
  const auto [input, target] = budgets(num_tokens, rng);
  std::vector<ModalitySelection> out(num_tokens.size());
  for (size_t m = 0; m < num_tokens.size(); ++m) {
    if (num_tokens[m] == 0) continue;  // missing: a placeholder, neither input nor target
    std::vector<int64_t> perm(static_cast<size_t>(num_tokens[m]));
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    out[m].input.assign(perm.begin(), perm.begin() + input[m]);
    out[m].target.assign(perm.begin() + input[m], perm.begin() + input[m] + target[m]);
  }
  return out;
}

std::vector<double> dataset_probabilities(const std::vector<int64_t>& sizes, const std::string& weighting) {
  std::vector<double> w;
  for (const int64_t s : sizes) {
    EGOM2P_CHECK(s >= 0, UsageError, "dataset size {} is negative", s);
    const double x = static_cast<double>(s);
    w.push_back(s == 0 ? 0.0 : weighting == "size" ? x : weighting == "log_size" ? std::log1p(x) : 1.0);
    EGOM2P_CHECK(weighting == "size" || weighting == "log_size" || weighting == "uniform", UsageError,
                 "sampler.dataset_weighting: '{}' is none of size, uniform, log_size", weighting);
  }
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  EGOM2P_CHECK(total > 0, DataError, "sampler: every dataset is empty");
  for (double& x : w) x /= total;
  return w;
}

}  // namespace egom2p
