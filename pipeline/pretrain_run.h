#pragma once
// `egom2p train`'s stage: multimodal masked pretraining of EgoM2P on a token database
// (design.md §7-9), or post-training initialised from another run's weights, on this process's
// rank of a data-parallel run.

#include "framework/config/config.h"

#include <string>

namespace egom2p::pipeline {

struct PretrainRequest {
  bool resume = false;  // continue from the newest checkpoint in `out`
  std::string init;     // a run folder or checkpoint whose weights start the run (post-training)
};

/// Trains under `config` (its `pretrain`, `train`, `sampler`, `model`, `distributed` sections),
/// with distributed already initialised. Rank 0 writes config.yaml, checkpoints, logs and model.pt.
/// UsageError / DataError before the first step for a config or database that cannot train.
void run_pretrain(Config& config, const PretrainRequest& request);

}  // namespace egom2p::pipeline
