// `egom2p bench train --config configs/pretrain/<name>.yaml`: EgoM2P training steps on random
// tokens in fp32 and bf16 autocast: step time, tokens/s, and model FLOP/s as a fraction of this
// machine's matmul peak measured in the same run; and the sampler's rate against what the
// trainer consumes. With --nproc N: the same steps on 1 process and on N data-parallel processes
// (1 thread each, batch per process), and the scaling efficiency.
#include "app/cli_common.h"
#include "app/local_launcher.h"
#include "pipeline/bench_train.h"

#include "framework/distributed/collectives.h"
#include "framework/distributed/distributed.h"
#include "framework/runtime/runtime.h"
#include "framework/training/trainer.h"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace egom2p::app {
namespace {

struct BenchTrainOptions {
  ConfigOptions config;
  pipeline::TrainBenchRequest request;  // its steps, warmup and batch; precisions from `precision`
  int64_t nproc = 1;
  std::string precision = "both";
  pipeline::TrainBenchRequest resolved() const {
    pipeline::TrainBenchRequest r = request;
    r.precisions.clear();
    for (const char* p : {"fp32", "bf16"})
      if (precision == "both" || precision == p) r.precisions.push_back(p);
    return r;
  }
};

/// Where the ranks of `bench train --nproc` leave rank 0's numbers for the launching process.
constexpr const char* kResultVariable = "EGOM2P_BENCH_TRAIN_RESULT";

void run_train_bench(const GlobalOptions& global, const BenchTrainOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  fmt::print("bench train: {}\n", describe_runtime());
  const pipeline::TrainBenchResult r = pipeline::bench_training(config, o.resolved());
  fmt::print("bench train: EgoM2P D {}, {} + {} layers: {} parameters; batch {} x ({} + {}) tokens\n", r.model.dim,
             r.model.encoder_layers, r.model.decoder_layers, r.parameters, r.batch, r.input_budget, r.target_budget);
  for (const pipeline::PrecisionResult& p : r.precisions) {
    const pipeline::StepTiming& t = p.timing;
    const double step_s = t.seconds / static_cast<double>(o.request.steps);
    const double gflops = t.flops / t.seconds / 1e9;
    fmt::print(
        "bench train: {}: {:.3f} s/step, {:.0f} tokens/s, {:.1f} model GFLOP/s = {:.1f} % of the {} matmul "
        "peak ({:.1f} GFLOP/s, 2048^3 measured now)\n",
        p.precision, step_s, t.tokens / t.seconds, gflops, 100.0 * gflops / p.peak_gflops, p.precision, p.peak_gflops);
    const double consumed = static_cast<double>(r.batch) / step_s;
    fmt::print(
        "bench train: {}: the trainer consumes {:.1f} samples/s; the sampler makes {:.0f} samples/s on one "
        "thread ({:.0f}x)\n",
        p.precision, consumed, r.samples_per_s, r.samples_per_s / consumed);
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
  const pipeline::TrainBenchRequest request = o.resolved();
  const auto timings = pipeline::bench_data_parallel(config, request);
  const int64_t batch = o.request.batch > 0 ? o.request.batch : config.section<TrainConfig>("train").batch_size;
  std::map<std::string, double> rates;  // precision -> tokens/s
  for (const std::string& precision : request.precisions) {
    const pipeline::StepTiming& t = timings.at(precision);
    rates[precision] = t.tokens / t.seconds;
    if (dist.is_main())
      fmt::print("bench train: {}: {} process{} x 1 thread x {} samples: {:.3f} s/step, {:.0f} tokens/s\n", precision,
                 dist.world_size(), dist.world_size() > 1 ? "es" : "", batch,
                 t.seconds / static_cast<double>(o.request.steps), rates[precision]);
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
  cmd->add_option("--steps", o->request.steps, "timed steps")->check(positive_number())->capture_default_str();
  cmd->add_option("--warmup", o->request.warmup, "untimed steps first")
      ->check(non_negative_number())
      ->capture_default_str();
  cmd->add_option("--batch", o->request.batch, "samples per step (default: train.batch_size)")
      ->check(positive_number());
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
