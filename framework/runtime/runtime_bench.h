#pragma once
// `egom2p bench runtime`: a transformer-MLP training step (two linears, GELU, backward, SGD),
// timed in fp32 and in bf16 autocast, to measure what the runtime settings (threads,
// allocator, OMP_WAIT_POLICY) do on this machine (design.md §12).

#include <cstdint>
#include <string>

namespace egom2p {

struct RuntimeBenchOptions {
  int64_t num_tokens = 2048;   // rows of the activation matrix (batch x sequence)
  int64_t dim = 768;           // model width; the MLP hidden is 4 x dim
  int64_t num_warmup = 3;      // untimed steps (design.md §12: >= 3)
  int64_t num_steps = 10;      // timed steps
  bool bf16_autocast = false;  // matmuls in bf16, master weights fp32
};

struct RuntimeBenchResult {
  double ms_per_step = 0;
  double gflops = 0;  // 3 x forward matmul FLOPs / time
};

RuntimeBenchResult bench_mlp_step(const RuntimeBenchOptions& options);

}  // namespace egom2p
