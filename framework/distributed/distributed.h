#pragma once
// Data-parallel runs on PyTorch's c10d (design.md §9): the rank layout comes from the launcher's
// environment like torchrun's (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT) or
// slurm's (SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID); the ranks meet at a TCPStore on the
// master and form a ProcessGroupGloo (CPU tensors; a CUDA build would use NCCL), which is then
// the process-wide collectives() every trainer, quantizer and loss uses. No c10d header leaks
// out of distributed.cpp. A failed collective throws DistributedError (framework/runtime/error.h).

#include "framework/config/config_visitor.h"

#include <c10/core/Device.h>

#include <cstdint>
#include <functional>
#include <string>

namespace egom2p {

/// `distributed:` — how the ranks of a multi-process run talk.
struct DistributedConfig {
  double timeout_s = 300;  // a collective (or the rendezvous) that waits longer fails the run
  double bucket_mb = 25;   // gradient all-reduce bucket size (PyTorch DDP's default)
  bool overlap = true;     // send buckets while backward is still running
  void visit(ConfigVisitor& v);
};

/// Where this process sits in the run.
struct LaunchEnv {
  int64_t rank = 0, world_size = 1, local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int64_t master_port = 29500;
  std::string launcher = "none";  // torchrun | slurm | none
};

/// Reads the variables through `get` (std::getenv in a process; a map in tests). torchrun's
/// names win over slurm's; MASTER_ADDR / MASTER_PORT are needed when WORLD_SIZE > 1 (under slurm,
/// set them in the batch script: docs/distributed.md). UsageError names a malformed variable.
LaunchEnv launch_env(const std::function<const char*(const char*)>& get);
LaunchEnv launch_env();  // this process's environment

/// When `env` names more than one rank: joins the TCPStore rendezvous and the process group and
/// installs it as collectives(); a single process is left as it is. Errors (no master, the
/// timeout) name the address and the rank. Call once, before building the model.
void init_distributed(const DistributedConfig& config, const LaunchEnv& env, c10::Device device);

}  // namespace egom2p
