#pragma once
// What `egom2p bench train` measures: EgoM2P training steps on random tokens (bench_sources.h)
// in fp32 and bf16 autocast, their model FLOP/s against this machine's matmul peak measured in
// the same run, and the sampler's rate against what the trainer consumes; on data-parallel
// ranks, the tokens/s of all of them.

#include "framework/config/config.h"
#include "framework/distributed/gradient_reducer.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "models/egom2p_model.h"
#include "pipeline/bench_sources.h"

#include <torch/optim/adamw.h>

#include <map>
#include <string>
#include <vector>

namespace egom2p::pipeline {

/// GFLOP/s of an n x n x n matmul in `dtype` (the peak a training step is measured against).
double matmul_gflops(at::ScalarType dtype, int64_t n = 2048);

struct TrainBenchRequest {
  int64_t steps = 5, warmup = 3;
  int64_t batch = 0;  // samples per step (per rank); 0: train.batch_size
  std::vector<std::string> precisions{"fp32", "bf16"};
};

struct StepTiming {
  double seconds = 0, flops = 0, tokens = 0;  // over the timed steps (tokens: all ranks)
};

struct PrecisionResult {
  std::string precision;
  StepTiming timing;
  double peak_gflops = 0;  // the matmul peak in this precision, measured just before
};

struct TrainBenchResult {
  models::EgoM2PConfig model;
  int64_t parameters = 0, batch = 0, input_budget = 0, target_budget = 0;
  double samples_per_s = 0;  // the sampler alone, on one thread
  std::vector<PrecisionResult> precisions;
};

/// The training steps of the config's model on one process.
TrainBenchResult bench_training(const Config& config, const TrainBenchRequest& request);

/// The same steps as this rank of a data-parallel group (distributed already initialized, one
/// thread per process): per precision, all ranks' tokens and the slowest rank's seconds.
std::map<std::string, StepTiming> bench_data_parallel(const Config& config, const TrainBenchRequest& request);

}  // namespace egom2p::pipeline
