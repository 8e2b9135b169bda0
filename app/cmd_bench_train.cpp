// `egom2p bench train --config configs/pretrain/<name>.yaml`: EgoM2P training steps on random
// tokens in fp32 and bf16 autocast: step time, tokens/s, and model FLOP/s as a fraction of this
// machine's matmul peak measured in the same run; and the sampler's rate against what the
// trainer consumes.
#include "app/bench_sources.h"
#include "app/cli_common.h"
#include "app/pretrain_setup.h"

#include "framework/dirichlet_sampler.h"
#include "framework/module_io.h"
#include "framework/runtime.h"
#include "framework/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>

namespace egom2p::app {
namespace {

/// GFLOP/s of an n x n x n matmul in `dtype` (the peak a training step is measured against).
double matmul_gflops(at::ScalarType dtype, int64_t n = 2048) {
  const at::Tensor a = at::randn({n, n}).to(dtype), b = at::randn({n, n}).to(dtype);
  for (int i = 0; i < 2; ++i) at::matmul(a, b);
  const int reps = 5;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) at::matmul(a, b);
  return 2.0 * static_cast<double>(n * n * n) * reps / seconds_since(t0) / 1e9;
}

struct BenchTrainOptions {
  ConfigOptions config;
  int64_t steps = 5, warmup = 3, batch = 0;
  std::string precision = "both";
};

void run_train_bench(const GlobalOptions& global, const BenchTrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  fmt::print("bench train: {}\n", describe_runtime());
  const auto mods = bench_modalities(config);
  const RandomTokenSource source(mods, 100);
  const auto& sc = config.section<SamplerConfig>("sampler");
  const DirichletSampler sampler(sc);
  const SampleStream stream(source, sampler, static_cast<uint64_t>(config.seed));
  const int64_t batch = o.batch > 0 ? o.batch : config.section<TrainConfig>("train").batch_size;
  models::EgoM2P model = build_model(config, mods);
  std::vector<int64_t> vocab;
  for (const auto& m : model->modalities()) vocab.push_back(m.vocab_size);
  fmt::print("bench train: EgoM2P D {}, {} + {} layers: {} parameters; batch {} x ({} + {}) tokens\n",
             model->config().dim, model->config().encoder_layers, model->config().decoder_layers,
             count_parameters(*model), batch, sc.input_budget, sc.target_budget);

  // The sampler alone, on this thread.
  auto t0 = std::chrono::steady_clock::now();
  std::vector<TokenBatch> batches;
  for (int64_t s = 0; s < o.warmup + o.steps; ++s) batches.push_back(stream.batch(s, batch));
  const double sample_rate = static_cast<double>(batches.size() * batch) / seconds_since(t0);

  torch::optim::AdamW optimizer(parameter_groups(*model, 0.05), torch::optim::AdamWOptions(1e-4).betas({0.9, 0.99}));
  model->train();
  for (const std::string precision : {"fp32", "bf16"}) {
    if (o.precision != "both" && o.precision != precision) continue;
    const bool bf16 = precision == "bf16";
    const double peak = matmul_gflops(bf16 ? at::kBFloat16 : at::kFloat);
    double seconds = 0, flops = 0, tokens = 0;
    for (int64_t s = 0; s < o.warmup + o.steps; ++s) {
      const TokenBatch& b = batches[static_cast<size_t>(s)];
      t0 = std::chrono::steady_clock::now();
      optimizer.zero_grad();
      {
        AutocastGuard autocast(bf16);
        model->forward(b).loss.backward();
      }
      torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
      optimizer.step();
      if (s < o.warmup) continue;
      seconds += seconds_since(t0);
      std::vector<int64_t> targets;
      for (int64_t m = 0; m < static_cast<int64_t>(vocab.size()); ++m)
        targets.push_back((b.target_modality.eq(m) & b.target_mask).sum().item<int64_t>());
      flops += models::egom2p_training_flops(model->config(), vocab, batch, sc.input_budget, sc.target_budget, targets);
      tokens += static_cast<double>(b.input_mask.sum().item<int64_t>() + b.target_mask.sum().item<int64_t>());
    }
    const double step_s = seconds / static_cast<double>(o.steps);
    const double gflops = flops / seconds / 1e9;
    fmt::print("bench train: {}: {:.3f} s/step, {:.0f} tokens/s, {:.1f} model GFLOP/s = {:.1f} % of the {} matmul "
               "peak ({:.1f} GFLOP/s, 2048^3 measured now)\n",
               precision, step_s, tokens / seconds, gflops, 100.0 * gflops / peak, precision, peak);
    fmt::print("bench train: {}: the trainer consumes {:.1f} samples/s; the sampler makes {:.0f} samples/s on one "
               "thread ({:.0f}x)\n",
               precision, static_cast<double>(batch) / step_s, sample_rate,
               sample_rate / (static_cast<double>(batch) / step_s));
  }
}

}  // namespace

void add_bench_train(CLI::App& bench, GlobalOptions& global) {
  auto o = std::make_shared<BenchTrainOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "train", "EgoM2P training steps (fp32 and bf16): tokens/s and model FLOP/s against the matmul peak");
  add_config_options(*cmd, o->config, /*file_required=*/false);
  cmd->add_option("--steps", o->steps, "timed steps")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed steps first")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--batch", o->batch, "samples per step (default: train.batch_size)")->check(CLI::PositiveNumber);
  cmd->add_option("--precision", o->precision, "fp32, bf16 or both")
      ->check(CLI::IsMember({"fp32", "bf16", "both"}))
      ->capture_default_str();
  cmd->callback([&global, o] { run_train_bench(global, *o); });
}

}  // namespace egom2p::app
