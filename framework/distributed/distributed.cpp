#include "framework/distributed/distributed.h"

#include "framework/config/config.h"
#include "framework/distributed/collectives.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

// The Gloo process group is compiled only where these are defined (LibTorch builds it with them).
#define USE_C10D_GLOO 1
#define USE_DISTRIBUTED 1
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <ATen/ATen.h>

#include <chrono>
#include <cstdlib>
#include <string>

namespace egom2p {

void DistributedConfig::visit(ConfigVisitor& v) {
  v.key("timeout_s", timeout_s,
        "seconds a collective or the rendezvous may wait for the other ranks before the run fails")
      .positive();
  v.key("bucket_mb", bucket_mb, "MiB of gradients per all-reduce bucket").positive();
  v.key("overlap", overlap, "all-reduce gradient buckets while backward is still running");
}

EGOM2P_REGISTER_CONFIG_SECTION(DistributedConfig, "distributed", "multi-process data-parallel training (c10d)");

namespace {

int64_t parse_count(const char* name, const char* value, int64_t min) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(value, &end, 10);
  EGOM2P_CHECK(errno == 0 && end != value && *end == '\0' && v >= min, UsageError,
               "environment variable {}={}: expected an integer >= {}", name, value, min);
  return static_cast<int64_t>(v);
}

/// A c10d collective's failure (a Gloo timeout, a closed connection), as our error.
[[noreturn]] void rethrow(const std::string& what, int64_t rank, int64_t world, double timeout_s,
                          const std::exception& e) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  throw DistributedError(fmt::format(
      "rank {} of {}: {} failed: another rank died, hung for more than distributed.timeout_s = {} s, or ran a "
      "different collective ({})",
      rank, world, what, timeout_s, c10 ? c10->msg() : std::string(e.what())));
}

class GlooCollectives final : public Collectives {
 public:
  GlooCollectives(c10::intrusive_ptr<c10d::ProcessGroup> group, int64_t rank, int64_t world, double timeout_s)
      : group_(std::move(group)), rank_(rank), world_(world), timeout_s_(timeout_s) {}

  int64_t rank() const override { return rank_; }
  int64_t world_size() const override { return world_; }

  std::unique_ptr<Work> all_reduce_sum_async(std::vector<at::Tensor>& tensors) override {
    return all_reduce(tensors, c10d::ReduceOp::SUM, "all_reduce");
  }
  void all_reduce_max(std::vector<at::Tensor>& tensors) override {
    all_reduce(tensors, c10d::ReduceOp::MAX, "all_reduce (max)")->wait();
  }
  at::Tensor all_gather(const at::Tensor& tensor) override {
    std::vector<std::vector<at::Tensor>> out(1);
    for (int64_t r = 0; r < world_; ++r) out[0].push_back(at::empty_like(tensor));
    std::vector<at::Tensor> in{tensor.contiguous()};
    start("all_gather", [&] { return group_->allgather(out, in); })->wait();
    return at::stack(out[0]);
  }
  void broadcast(std::vector<at::Tensor>& tensors, int64_t root) override {
    c10d::BroadcastOptions o;
    o.rootRank = root;
    for (at::Tensor& t : tensors) {  // Gloo broadcasts one tensor per call
      std::vector<at::Tensor> one{t};
      start("broadcast", [&] { return group_->broadcast(one, o); })->wait();
    }
  }
  void barrier() override {
    start("barrier", [&] { return group_->barrier(); })->wait();
  }

 private:
  class GlooWork final : public Work {
   public:
    GlooWork(c10::intrusive_ptr<c10d::Work> work, std::string what, const GlooCollectives& owner)
        : work_(std::move(work)), what_(std::move(what)), owner_(owner) {}
    void wait() override {
      try {
        work_->wait();
      } catch (const std::exception& e) {
        rethrow(what_, owner_.rank_, owner_.world_, owner_.timeout_s_, e);
      }
    }

   private:
    c10::intrusive_ptr<c10d::Work> work_;
    std::string what_;
    const GlooCollectives& owner_;
  };

  template <class Start>
  std::unique_ptr<Work> start(const std::string& what, Start&& fn) {
    try {
      return std::make_unique<GlooWork>(fn(), what, *this);
    } catch (const std::exception& e) {
      rethrow(what, rank_, world_, timeout_s_, e);
    }
  }

  /// Gloo reduces a list of tensors as one per device, so they must be alike: several tensors
  /// are packed into one buffer, reduced, and unpacked when the work is waited for.
  std::unique_ptr<Work> all_reduce(std::vector<at::Tensor>& tensors, c10d::ReduceOp op, const std::string& what) {
    c10d::AllreduceOptions o;
    o.reduceOp = op;
    if (tensors.size() == 1 && tensors[0].is_contiguous())
      return start(what, [&] { return group_->allreduce(tensors, o); });
    std::vector<at::Tensor> flat;
    for (const at::Tensor& t : tensors) flat.push_back(t.reshape({-1}).to(tensors[0].scalar_type()));
    auto packed = std::make_shared<std::vector<at::Tensor>>(std::vector<at::Tensor>{at::cat(flat)});
    auto inner = start(what, [&] { return group_->allreduce(*packed, o); });
    return std::make_unique<UnpackWork>(std::move(inner), packed, tensors);
  }

  class UnpackWork final : public Work {
   public:
    UnpackWork(std::unique_ptr<Work> inner, std::shared_ptr<std::vector<at::Tensor>> packed,
               std::vector<at::Tensor> targets)
        : inner_(std::move(inner)), packed_(std::move(packed)), targets_(std::move(targets)) {}
    void wait() override {
      inner_->wait();
      int64_t offset = 0;
      for (at::Tensor& t : targets_) {
        t.copy_((*packed_)[0].narrow(0, offset, t.numel()).view(t.sizes()));
        offset += t.numel();
      }
    }

   private:
    std::unique_ptr<Work> inner_;
    std::shared_ptr<std::vector<at::Tensor>> packed_;
    std::vector<at::Tensor> targets_;  // handles sharing the caller's storage
  };

  c10::intrusive_ptr<c10d::ProcessGroup> group_;
  int64_t rank_, world_;
  double timeout_s_;
};

}  // namespace

LaunchEnv launch_env(const std::function<const char*(const char*)>& get) {
  LaunchEnv env;
  auto value = [&](const char* name) -> const char* {
    const char* v = get(name);
    return v && *v ? v : nullptr;
  };
  if (value("WORLD_SIZE")) {
    env.launcher = "torchrun";
    env.world_size = parse_count("WORLD_SIZE", value("WORLD_SIZE"), 1);
    EGOM2P_CHECK(value("RANK"), UsageError, "WORLD_SIZE={} is set but RANK is not", env.world_size);
    env.rank = parse_count("RANK", value("RANK"), 0);
    env.local_rank = value("LOCAL_RANK") ? parse_count("LOCAL_RANK", value("LOCAL_RANK"), 0) : env.rank;
  } else if (value("SLURM_NTASKS")) {
    env.launcher = "slurm";
    env.world_size = parse_count("SLURM_NTASKS", value("SLURM_NTASKS"), 1);
    EGOM2P_CHECK(value("SLURM_PROCID"), UsageError, "SLURM_NTASKS={} is set but SLURM_PROCID is not", env.world_size);
    env.rank = parse_count("SLURM_PROCID", value("SLURM_PROCID"), 0);
    env.local_rank = value("SLURM_LOCALID") ? parse_count("SLURM_LOCALID", value("SLURM_LOCALID"), 0) : 0;
  }
  EGOM2P_CHECK(env.rank < env.world_size, UsageError, "rank {} is not below the world size {} ({} environment)",
               env.rank, env.world_size, env.launcher);
  if (env.world_size > 1) {
    EGOM2P_CHECK(value("MASTER_ADDR") && value("MASTER_PORT"), UsageError,
                 "a {}-rank run ({} environment) needs MASTER_ADDR and MASTER_PORT: the host and port of rank 0's "
                 "rendezvous (see docs/distributed.md)",
                 env.world_size, env.launcher);
    env.master_addr = value("MASTER_ADDR");
    env.master_port = parse_count("MASTER_PORT", value("MASTER_PORT"), 1);
    EGOM2P_CHECK(env.master_port <= 65535, UsageError, "MASTER_PORT={}: not a port", env.master_port);
  }
  return env;
}

LaunchEnv launch_env() {
  return launch_env([](const char* name) { return std::getenv(name); });
}

void init_distributed(const DistributedConfig& config, const LaunchEnv& env, c10::Device device) {
  if (env.world_size <= 1) return;
  EGOM2P_CHECK(device.is_cpu(), UsageError,
               "distributed training on {} needs LibTorch's NCCL process group; this build has Gloo (CPU) only",
               device.str());
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(config.timeout_s * 1000));
  c10::intrusive_ptr<c10d::ProcessGroup> group;
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(env.master_port);
    so.isServer = env.rank == 0;
    so.numWorkers = static_cast<size_t>(env.world_size);
    so.waitWorkers = true;
    so.timeout = timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(env.master_addr, so);
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
    options->devices.push_back(ifname && *ifname ? c10d::ProcessGroupGloo::createDeviceForInterface(ifname)
                                                 : c10d::ProcessGroupGloo::createDefaultDevice());
    options->threads = 2;
    group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, static_cast<int>(env.rank),
                                                        static_cast<int>(env.world_size), options);
  } catch (const std::exception& e) {
    const auto* c10 = dynamic_cast<const c10::Error*>(&e);
    throw DistributedError(fmt::format("rank {} of {}: cannot join the rendezvous at {}:{} within {} s: {}", env.rank,
                                       env.world_size, env.master_addr, env.master_port, config.timeout_s,
                                       c10 ? c10->msg() : std::string(e.what())));
  }
  set_collectives(std::make_shared<GlooCollectives>(group, env.rank, env.world_size, config.timeout_s));
  log::info("distributed: rank {} of {} (local {}, {}), Gloo via {}:{}", env.rank, env.world_size, env.local_rank,
            env.launcher, env.master_addr, env.master_port);
}

}  // namespace egom2p
