#pragma once
// The ranks of the distributed tests are this test executable run again (design.md §12: real
// processes on loopback, no mock of c10d). A worker reads its part from the environment:
//   EGOM2P_DIST_WORKER   egom2p | vqvae: what it trains
//   EGOM2P_DIST_OUT      its run folder (rank 0 writes checkpoints and model.pt there)
//   EGOM2P_DIST_STEPS, EGOM2P_DIST_BATCH (global), EGOM2P_DIST_TIMEOUT_S, EGOM2P_DIST_RESUME=1
//   EGOM2P_DIST_FAULT    die | hang, at the start of step EGOM2P_DIST_FAULT_STEP
// plus the launcher variables (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT); none: one process.

#include <map>
#include <string>

namespace egom2p::test {

/// Runs the worker named by EGOM2P_DIST_WORKER; returns the process exit code.
int run_distributed_worker(const std::string& scenario);

/// Starts this executable as a worker with `env` added; stdout and stderr go to `log`.
int spawn_worker(const std::map<std::string, std::string>& env, const std::string& log);

/// Waits for `pid` up to `timeout_s`; returns its exit code, 128 + signal, or -1 on timeout.
int wait_worker(int pid, double timeout_s);

/// A loopback port that was free a moment ago.
int free_loopback_port();

}  // namespace egom2p::test
