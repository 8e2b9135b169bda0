// `egom2p bench <stage>`: throughput numbers. Stages join as their issues land; `runtime`
// measures a training step under the runtime settings of the config.
#include "app/cli_common.h"

#include "framework/config.h"
#include "framework/runtime.h"
#include "framework/runtime_bench.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct BenchRuntimeOptions {
  ConfigOptions config;
  RuntimeBenchOptions bench;
};

void run_runtime(const GlobalOptions& global, const BenchRuntimeOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  fmt::print("bench runtime: {}\n", describe_runtime());
  fmt::print("bench runtime: MLP step {} tokens x {} -> {} -> {}, {} timed steps after {} warm-up\n",
             o.bench.num_tokens, o.bench.dim, 4 * o.bench.dim, o.bench.dim, o.bench.num_steps,
             o.bench.num_warmup);
  for (const bool bf16 : {false, true}) {
    RuntimeBenchOptions b = o.bench;
    b.bf16_autocast = bf16;
    const RuntimeBenchResult r = bench_mlp_step(b);
    fmt::print("bench runtime: {:<13} {:8.1f} ms/step {:7.1f} GFLOP/s\n",
               bf16 ? "bf16 autocast" : "fp32", r.ms_per_step, r.gflops);
  }
}

}  // namespace

void add_cmd_bench(CLI::App& app, GlobalOptions& global) {
  CLI::App* bench = app.add_subcommand("bench", "throughput and latency numbers of a stage");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchRuntimeOptions>();
  CLI::App* runtime = bench->add_subcommand(
      "runtime", "an MLP training step in fp32 and bf16 under the config's runtime settings");
  add_config_options(*runtime, o->config, /*file_required=*/false);
  runtime->add_option("--tokens", o->bench.num_tokens, "rows per step")->check(CLI::PositiveNumber);
  runtime->add_option("--dim", o->bench.dim, "model width")->check(CLI::PositiveNumber);
  runtime->add_option("--steps", o->bench.num_steps, "timed steps")->check(CLI::PositiveNumber);
  runtime->callback([&global, o] { run_runtime(global, *o); });
}

}  // namespace egom2p::app
