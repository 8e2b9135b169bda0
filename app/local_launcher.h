#pragma once
// `--nproc N` of the training commands: a torchrun for one machine. The command re-executes
// itself N times as ranks 0..N-1 of one run and waits for them.

#include "framework/distributed/distributed.h"

#include <cstdint>
#include <map>
#include <string>

namespace CLI {
class App;
}

namespace egom2p::app {

/// Adds `--nproc N` to a training command.
void add_nproc_option(CLI::App& cmd, int64_t& nproc);

/// True when this process should launch `nproc` local ranks instead of training itself: N > 1
/// and no launcher has made it a rank already.
bool should_launch_ranks(int64_t nproc);

/// Starts this process's command line (without --nproc) `nproc` times with RANK, WORLD_SIZE,
/// LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR=127.0.0.1 and a free MASTER_PORT (plus `env`),
/// and waits. SIGINT / SIGTERM are passed on to the ranks. When a rank fails, the others get
/// the collective timeout plus `grace_s` to stop on their own, then are killed; DistributedError
/// then names the rank that failed first and how.
void run_local_ranks(int64_t nproc, const DistributedConfig& config, const std::map<std::string, std::string>& env = {},
                     double grace_s = 10);

}  // namespace egom2p::app
