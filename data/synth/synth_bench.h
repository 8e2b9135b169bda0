#pragma once
// `egom2p bench synth`: the synthetic generator's cost, rendering alone on one thread and the
// whole of it (render, encode, write) on its workers.

#include "data/synth/synth.h"

#include <cstdint>

namespace egom2p::data::synth {

struct SynthBenchResult {
  int64_t rendered = 0;  // frames rendered alone
  double render_s = 0;
  SynthSummary total;  // the full generation, into a scratch folder removed afterwards
};

/// `frames` frames of the first recording's walk rendered on this thread, then `config`
/// generated into a temporary folder with `workers` workers.
SynthBenchResult bench_synth(const SynthConfig& config, uint64_t seed, int64_t workers, int64_t frames = 150);

}  // namespace egom2p::data::synth
