#include "pipeline/bench_train.h"

#include "framework/distributed/collectives.h"
#include "framework/distributed/distributed.h"
#include "framework/io/module_io.h"
#include "framework/training/autocast_scope.h"
#include "framework/training/trainer.h"
#include "pipeline/pretrain_setup.h"

#include <torch/torch.h>

#include <chrono>

namespace egom2p::pipeline {

double matmul_gflops(at::ScalarType dtype, int64_t n) {
  const at::Tensor a = at::randn({n, n}).to(dtype), b = at::randn({n, n}).to(dtype);
  for (int i = 0; i < 2; ++i) at::matmul(a, b);
  const int reps = 5;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) at::matmul(a, b);
  return 2.0 * static_cast<double>(n * n * n) * reps / seconds_since(t0) / 1e9;
}

namespace {

/// The entries without tokenizer files: model.code_embeddings then reads untrained tokenizers.
std::vector<TokenModalityInfo> untrained(std::vector<TokenModalityInfo> mods) {
  for (auto& m : mods) m.tokenizer.clear();
  return mods;
}

/// What both benches train: random tokens of every modality through the config's sampler, and
/// the model of the config.
struct BenchModel {
  BenchModel(const Config& config, int64_t batch_option)
      : mods(bench_modalities(config)),
        source(mods, 100),
        sc(config.section<SamplerConfig>("sampler")),
        sampler(sc, modality_names(mods)),
        stream(source, sampler, static_cast<uint64_t>(config.seed)),
        batch(batch_option > 0 ? batch_option : config.section<TrainConfig>("train").batch_size),
        model(build_model(config, untrained(mods))),
        optimizer(parameter_groups(*model, 0.05), torch::optim::AdamWOptions(1e-4).betas({0.9, 0.99})) {
    for (const auto& m : model->modalities()) vocab.push_back(m.vocab_size);
    model->train();
  }
  /// `count` sampled batches of `batch` samples (this rank's share of each when data parallel).
  std::vector<TokenBatch> make_batches(int64_t count, int64_t rank = 0, int64_t world = 1) const {
    std::vector<TokenBatch> batches;
    for (int64_t s = 0; s < count; ++s) batches.push_back(stream.batch(s, batch, rank, world));
    return batches;
  }
  StepTiming time_steps(const std::vector<TokenBatch>& batches, int64_t warmup, bool bf16, GradientReducer* reducer);
  double step_flops(const TokenBatch& b) const;

  std::vector<TokenModalityInfo> mods;
  RandomTokenSource source;
  SamplerConfig sc;
  DirichletSampler sampler;
  SampleStream stream;  // of source and sampler above
  int64_t batch;
  models::EgoM2P model;
  torch::optim::AdamW optimizer;
  std::vector<int64_t> vocab;
};

double BenchModel::step_flops(const TokenBatch& b) const {
  std::vector<int64_t> targets;
  for (int64_t m = 0; m < static_cast<int64_t>(vocab.size()); ++m)
    targets.push_back((b.target_modality.eq(m) & b.target_mask).sum().item<int64_t>());
  return models::egom2p_training_flops(model->config(), vocab, b.input_mask.size(0), sc.input_budget, sc.target_budget,
                                       targets);
}

/// Training steps on `batches` (the first `warmup` untimed); data parallel when `reducer` is set.
StepTiming BenchModel::time_steps(const std::vector<TokenBatch>& batches, int64_t warmup, bool bf16,
                                  GradientReducer* reducer) {
  StepTiming t;
  for (size_t s = 0; s < batches.size(); ++s) {
    const TokenBatch& b = batches[s];
    const auto t0 = std::chrono::steady_clock::now();
    optimizer.zero_grad();
    {
      AutocastScope autocast(bf16);
      if (reducer) reducer->begin_backward(true);
      model->forward(b).loss.backward();
    }
    if (reducer) reducer->finish();
    torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
    optimizer.step();
    if (static_cast<int64_t>(s) < warmup) continue;
    t.seconds += seconds_since(t0);
    t.flops += step_flops(b);
    t.tokens += static_cast<double>(b.input_mask.sum().item<int64_t>() + b.target_mask.sum().item<int64_t>());
  }
  return t;
}

}  // namespace

TrainBenchResult bench_training(const Config& config, const TrainBenchRequest& request) {
  BenchModel bench(config, request.batch);
  TrainBenchResult r;
  r.model = bench.model->config();
  r.parameters = count_parameters(*bench.model);
  r.batch = bench.batch;
  r.input_budget = bench.sc.input_budget;
  r.target_budget = bench.sc.target_budget;
  const auto t0 = std::chrono::steady_clock::now();  // the sampler alone, on this thread
  const std::vector<TokenBatch> batches = bench.make_batches(request.warmup + request.steps);
  r.samples_per_s = static_cast<double>(batches.size()) * static_cast<double>(bench.batch) / seconds_since(t0);
  for (const std::string& precision : request.precisions) {
    const bool bf16 = precision == "bf16";
    PrecisionResult p{precision, {}, matmul_gflops(bf16 ? at::kBFloat16 : at::kFloat)};
    p.timing = bench.time_steps(batches, request.warmup, bf16, nullptr);
    r.precisions.push_back(p);
  }
  return r;
}

std::map<std::string, StepTiming> bench_data_parallel(const Config& config, const TrainBenchRequest& request) {
  const auto& dc = config.section<DistributedConfig>("distributed");
  Collectives& dist = collectives();
  BenchModel bench(config, request.batch);
  const std::vector<TokenBatch> batches =
      bench.make_batches(request.warmup + request.steps, dist.rank(), dist.world_size());
  const std::unique_ptr<GradientReducer> reducer =
      join_data_parallel(*bench.model, GradientSync{dc.bucket_mb, dc.overlap});
  std::map<std::string, StepTiming> timings;
  for (const std::string& precision : request.precisions) {
    StepTiming t = bench.time_steps(batches, request.warmup, precision == "bf16", reducer.get());
    if (dist.distributed()) {  // all ranks' tokens, the slowest rank's time
      std::vector<at::Tensor> tokens{at::tensor({t.tokens}, at::kDouble)},
          seconds{at::tensor({t.seconds}, at::kDouble)};
      dist.all_reduce_sum(tokens);
      dist.all_reduce_max(seconds);
      t.tokens = tokens[0].item<double>();
      t.seconds = seconds[0].item<double>();
    }
    timings[precision] = t;
  }
  return timings;
}

}  // namespace egom2p::pipeline
