// `egom2p bench train --config configs/pretrain/<name>.yaml`: EgoM2P training steps on random
// tokens in fp32 and bf16 autocast: step time, tokens/s, and model FLOP/s as a fraction of this
// machine's matmul peak measured in the same run; and the sampler's rate against what the
// trainer consumes. With --nproc N: the same steps on 1 process and on N data-parallel processes
// (1 thread each, batch per process), and the scaling efficiency.
#include "app/cli_common.h"
#include "app/local_launcher.h"
#include "pipeline/bench_sources.h"
#include "pipeline/pretrain_setup.h"

#include "framework/distributed/collectives.h"
#include "framework/distributed/distributed.h"
#include "framework/distributed/gradient_reducer.h"
#include "framework/io/module_io.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/training/autocast_scope.h"
#include "framework/training/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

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
  int64_t steps = 5, warmup = 3, batch = 0, nproc = 1;
  std::string precision = "both";
};

/// Where the ranks of `bench train --nproc` leave rank 0's numbers for the launching process.
constexpr const char* kResultVariable = "EGOM2P_BENCH_TRAIN_RESULT";

struct Timing {
  double seconds = 0, flops = 0, tokens = 0;  // over the timed steps (tokens: all ranks)
};

/// What both benches train: random tokens of every modality through the config's sampler, and
/// the model of the config.
struct BenchModel {
  /// The entries without tokenizer files: model.code_embeddings then reads untrained tokenizers.
  static std::vector<TokenModalityInfo> untrained(std::vector<TokenModalityInfo> mods) {
    for (auto& m : mods) m.tokenizer.clear();
    return mods;
  }
  BenchModel(const Config& config, int64_t batch_option)
      : mods(bench_modalities(config)),
        source(mods, 100),
        sc(config.section<SamplerConfig>("sampler")),
        sampler(sc, modality_names(mods)),
        stream(source, sampler, static_cast<uint64_t>(config.seed)),
        batch(batch_option > 0 ? batch_option : config.section<TrainConfig>("train").batch_size),
        model(build_model(config, untrained(mods))) {
    for (const auto& m : model->modalities()) vocab.push_back(m.vocab_size);
  }
  /// `count` sampled batches of `batch` samples (this rank's share of each when data parallel).
  std::vector<TokenBatch> make_batches(int64_t count, int64_t rank = 0, int64_t world = 1) const {
    std::vector<TokenBatch> batches;
    for (int64_t s = 0; s < count; ++s) batches.push_back(stream.batch(s, batch, rank, world));
    return batches;
  }
  Timing time_steps(torch::optim::AdamW& optimizer, const std::vector<TokenBatch>& batches, int64_t warmup, bool bf16,
                    GradientReducer* reducer);
  std::vector<TokenModalityInfo> mods;
  RandomTokenSource source;
  SamplerConfig sc;
  DirichletSampler sampler;
  SampleStream stream;  // of source and sampler above
  int64_t batch;
  models::EgoM2P model;
  std::vector<int64_t> vocab;
};

/// Training steps on `batches` (the first `warmup` untimed); data parallel when `reducer` is set.
Timing BenchModel::time_steps(torch::optim::AdamW& optimizer, const std::vector<TokenBatch>& batches, int64_t warmup,
                              bool bf16, GradientReducer* reducer) {
  Timing t;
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
    std::vector<int64_t> targets;
    for (int64_t m = 0; m < static_cast<int64_t>(vocab.size()); ++m)
      targets.push_back((b.target_modality.eq(m) & b.target_mask).sum().item<int64_t>());
    t.flops += models::egom2p_training_flops(model->config(), vocab, b.input_mask.size(0), sc.input_budget,
                                             sc.target_budget, targets);
    t.tokens += static_cast<double>(b.input_mask.sum().item<int64_t>() + b.target_mask.sum().item<int64_t>());
  }
  return t;
}

void run_train_bench(const GlobalOptions& global, const BenchTrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  fmt::print("bench train: {}\n", describe_runtime());
  BenchModel bench(config, o.batch);
  models::EgoM2P& model = bench.model;
  const int64_t batch = bench.batch;
  fmt::print("bench train: EgoM2P D {}, {} + {} layers: {} parameters; batch {} x ({} + {}) tokens\n",
             model->config().dim, model->config().encoder_layers, model->config().decoder_layers,
             count_parameters(*model), batch, bench.sc.input_budget, bench.sc.target_budget);

  // The sampler alone, on this thread.
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<TokenBatch> batches = bench.make_batches(o.warmup + o.steps);
  const double sample_rate = static_cast<double>(batches.size() * batch) / seconds_since(t0);

  torch::optim::AdamW optimizer(parameter_groups(*model, 0.05), torch::optim::AdamWOptions(1e-4).betas({0.9, 0.99}));
  model->train();
  for (const std::string precision : {"fp32", "bf16"}) {
    if (o.precision != "both" && o.precision != precision) continue;
    const bool bf16 = precision == "bf16";
    const double peak = matmul_gflops(bf16 ? at::kBFloat16 : at::kFloat);
    const Timing t = bench.time_steps(optimizer, batches, o.warmup, bf16, nullptr);
    const double step_s = t.seconds / static_cast<double>(o.steps);
    const double gflops = t.flops / t.seconds / 1e9;
    fmt::print(
        "bench train: {}: {:.3f} s/step, {:.0f} tokens/s, {:.1f} model GFLOP/s = {:.1f} % of the {} matmul "
        "peak ({:.1f} GFLOP/s, 2048^3 measured now)\n",
        precision, step_s, t.tokens / t.seconds, gflops, 100.0 * gflops / peak, precision, peak);
    fmt::print(
        "bench train: {}: the trainer consumes {:.1f} samples/s; the sampler makes {:.0f} samples/s on one "
        "thread ({:.0f}x)\n",
        precision, static_cast<double>(batch) / step_s, sample_rate,
        sample_rate / (static_cast<double>(batch) / step_s));
  }
}

/// `bench train --nproc N`: 1 process, then N data-parallel ranks (this command started again),
/// each with 1 thread and `batch` samples per step; prints tokens/s of both and the efficiency.
void run_scaling_bench(const GlobalOptions& global, const BenchTrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  const auto& dc = config.section<DistributedConfig>("distributed");
  const bool launcher = should_launch_ranks(o.nproc);
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  set_threads(1);  // one thread per process: the scaling of processes, not of threads
  if (!launcher) init_distributed(dc, launch_env(), rc.device);
  Collectives& dist = collectives();
  BenchModel bench(config, o.batch);
  models::EgoM2P& model = bench.model;
  const int64_t batch = bench.batch;
  const std::vector<TokenBatch> batches = bench.make_batches(o.warmup + o.steps, dist.rank(), dist.world_size());
  const std::unique_ptr<GradientReducer> reducer = join_data_parallel(*model, GradientSync{dc.bucket_mb, dc.overlap});
  torch::optim::AdamW optimizer(parameter_groups(*model, 0.05), torch::optim::AdamWOptions(1e-4).betas({0.9, 0.99}));
  model->train();
  std::map<std::string, double> rates;  // precision -> tokens/s
  for (const std::string precision : {"fp32", "bf16"}) {
    if (o.precision != "both" && o.precision != precision) continue;
    Timing t = bench.time_steps(optimizer, batches, o.warmup, precision == "bf16", reducer.get());
    if (dist.distributed()) {  // all ranks' tokens over the slowest rank's time
      std::vector<at::Tensor> tokens{at::tensor({t.tokens}, at::kDouble)},
          seconds{at::tensor({t.seconds}, at::kDouble)};
      dist.all_reduce_sum(tokens);
      dist.all_reduce_max(seconds);
      t.tokens = tokens[0].item<double>();
      t.seconds = seconds[0].item<double>();
    }
    rates[precision] = t.tokens / t.seconds;
    if (dist.is_main())
      fmt::print("bench train: {}: {} process{} x 1 thread x {} samples: {:.3f} s/step, {:.0f} tokens/s\n", precision,
                 dist.world_size(), dist.world_size() > 1 ? "es" : "", batch, t.seconds / static_cast<double>(o.steps),
                 rates[precision]);
  }
  if (!launcher) {  // a rank: rank 0 reports to the launching process
    const char* result = std::getenv(kResultVariable);
    if (dist.is_main() && result) {
      std::ofstream out(result);
      for (const auto& [p, r] : rates) out << p << " " << r << "\n";
    }
    return;
  }
  const std::filesystem::path result = std::filesystem::temp_directory_path() /
                                       fmt::format("egom2p-bench-train-{}.txt", static_cast<long long>(::getpid()));
  run_local_ranks(o.nproc, dc, {{kResultVariable, result.string()}});
  std::ifstream in(result);
  std::string precision;
  double rate = 0;
  while (in >> precision >> rate)
    fmt::print(
        "bench train: {}: {} processes: {:.0f} tokens/s vs {:.0f} on 1 process: speed-up {:.2f}x, scaling "
        "efficiency {:.0f} %\n",
        precision, o.nproc, rate, rates[precision], rate / rates[precision],
        100.0 * rate / (static_cast<double>(o.nproc) * rates[precision]));
  std::error_code ec;
  std::filesystem::remove(result, ec);
}

}  // namespace

void add_bench_train(CLI::App& bench, GlobalOptions& global) {
  auto o = std::make_shared<BenchTrainOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "train", "EgoM2P training steps (fp32 and bf16): tokens/s and model FLOP/s against the matmul peak");
  add_config_options(*cmd, o->config, /*file_required=*/false);
  cmd->add_option("--steps", o->steps, "timed steps")->check(positive_number())->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed steps first")->check(non_negative_number())->capture_default_str();
  cmd->add_option("--batch", o->batch, "samples per step (default: train.batch_size)")->check(positive_number());
  cmd->add_option("--precision", o->precision, "fp32, bf16 or both")
      ->check(CLI::IsMember({"fp32", "bf16", "both"}))
      ->capture_default_str();
  cmd->add_option("--nproc", o->nproc,
                  "also run N data-parallel processes (1 thread each, --batch samples each) and report the scaling")
      ->check(positive_number())
      ->capture_default_str();
  cmd->callback([&global, o] {
    if (o->nproc > 1 || launch_env().world_size > 1)
      run_scaling_bench(global, *o);  // the launcher or a rank
    else
      run_train_bench(global, *o);
  });
}

}  // namespace egom2p::app
