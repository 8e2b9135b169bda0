#include "framework/runtime/runtime_bench.h"

#include "framework/training/autocast_scope.h"

#include <ATen/ATen.h>
#include <torch/torch.h>

#include <chrono>

namespace egom2p {

RuntimeBenchResult bench_mlp_step(const RuntimeBenchOptions& o) {
  torch::manual_seed(0);
  torch::nn::Linear fc1(o.dim, 4 * o.dim), fc2(4 * o.dim, o.dim);
  std::vector<at::Tensor> params;
  for (auto& p : fc1->parameters()) params.push_back(p);
  for (auto& p : fc2->parameters()) params.push_back(p);
  torch::optim::SGD sgd(params, torch::optim::SGDOptions(1e-4));

  auto step = [&] {
    AutocastScope autocast(o.bf16_autocast);
    // Fresh activations every step, as a real data loader gives: this is what the allocator
    // settings are about.
    const at::Tensor x = at::randn({o.num_tokens, o.dim});
    const at::Tensor y = fc2(at::gelu(fc1(x)));
    const at::Tensor loss = y.to(at::kFloat).pow(2).mean();
    sgd.zero_grad();
    loss.backward();
    sgd.step();
  };
  for (int64_t i = 0; i < o.num_warmup; ++i) step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < o.num_steps; ++i) step();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  RuntimeBenchResult r;
  r.ms_per_step = 1e3 * seconds / std::max<int64_t>(1, o.num_steps);
  const double forward_flops = 2.0 * 2.0 * o.num_tokens * o.dim * (4.0 * o.dim);
  r.gflops = 3.0 * forward_flops / (r.ms_per_step * 1e-3) / 1e9;
  return r;
}

}  // namespace egom2p
