// The single-process pieces of data parallelism: the rank environment, gradient buckets and the
// reducer's hooks, the identities of the collectives in one process.
#include "framework/distributed/distributed.h"
#include "framework/distributed/collectives.h"
#include "framework/distributed/gradient_reducer.h"
#include "framework/runtime/error.h"

#include <torch/torch.h>
#include <catch2/catch.hpp>

#include <map>

using namespace egom2p;

namespace {

LaunchEnv env_of(const std::map<std::string, std::string>& vars) {
  return launch_env([&](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  });
}

std::string error_of(const std::map<std::string, std::string>& vars) {
  try {
    env_of(vars);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

/// Two ranks that hold the same values: a sum doubles a tensor (what the reducer must halve).
class MirroredPair final : public Collectives {
 public:
  int64_t world_size() const override { return 2; }
  std::unique_ptr<Work> all_reduce_sum_async(std::vector<at::Tensor>& tensors) override {
    for (at::Tensor& t : tensors) t.mul_(2);
    ++calls;
    return std::make_unique<Work>();
  }
  int calls = 0;
};

}  // namespace

TEST_CASE("launch_env reads torchrun's and slurm's variables", "[unit][distributed]") {
  SECTION("none: one process") {
    const LaunchEnv e = env_of({});
    CHECK(e.world_size == 1);
    CHECK(e.rank == 0);
    CHECK(e.launcher == "none");
  }
  SECTION("torchrun") {
    const LaunchEnv e = env_of(
        {{"RANK", "3"}, {"WORLD_SIZE", "4"}, {"LOCAL_RANK", "1"}, {"MASTER_ADDR", "node7"}, {"MASTER_PORT", "29501"}});
    CHECK(e.launcher == "torchrun");
    CHECK(e.rank == 3);
    CHECK(e.world_size == 4);
    CHECK(e.local_rank == 1);
    CHECK(e.master_addr == "node7");
    CHECK(e.master_port == 29501);
  }
  SECTION("slurm, and torchrun's names win when both are set") {
    const std::map<std::string, std::string> slurm{{"SLURM_PROCID", "5"},
                                                   {"SLURM_NTASKS", "8"},
                                                   {"SLURM_LOCALID", "1"},
                                                   {"MASTER_ADDR", "n0"},
                                                   {"MASTER_PORT", "1234"}};
    const LaunchEnv e = env_of(slurm);
    CHECK(e.launcher == "slurm");
    CHECK(e.rank == 5);
    CHECK(e.world_size == 8);
    CHECK(e.local_rank == 1);
    auto both = slurm;
    both["RANK"] = "0";
    both["WORLD_SIZE"] = "2";
    CHECK(env_of(both).world_size == 2);
  }
  SECTION("mistakes are named") {
    CHECK_THAT(error_of({{"RANK", "0"}, {"WORLD_SIZE", "2"}}), Catch::Contains("needs MASTER_ADDR and MASTER_PORT"));
    CHECK_THAT(error_of({{"WORLD_SIZE", "2"}}), Catch::Contains("RANK is not"));
    CHECK_THAT(error_of({{"RANK", "x"}, {"WORLD_SIZE", "2"}}), Catch::Contains("RANK=x: expected an integer"));
    CHECK_THAT(error_of({{"RANK", "2"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "1"}}),
               Catch::Contains("rank 2 is not below the world size 2"));
    CHECK_THAT(error_of({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "a"}, {"MASTER_PORT", "70000"}}),
               Catch::Contains("not a port"));
  }
}

TEST_CASE("Gradient buckets group whole parameters up to the bucket size", "[unit][distributed]") {
  using B = std::vector<std::vector<size_t>>;
  CHECK(GradientReducer::assign_buckets({5, 5, 5, 20, 1}, 10) == B{{0, 1}, {2, 3}, {4}});
  CHECK(GradientReducer::assign_buckets({50}, 10) == B{{0}});  // never split
  CHECK(GradientReducer::assign_buckets({1, 1, 1}, 100) == B{{0, 1, 2}});
}

TEST_CASE("One process: the collectives are identities", "[unit][distributed]") {
  REQUIRE_FALSE(collectives().distributed());
  const at::Tensor counts = at::tensor({3.0, 0.0});
  CHECK(data_parallel_count(counts).equal(counts));
  const at::Tensor rows = at::arange(12).view({3, 4});
  CHECK(gather_global_batch(rows).equal(rows));
  CHECK(collectives().all_gather(rows).sizes() == at::IntArrayRef{1, 3, 4});
}

TEST_CASE("The gradient reducer averages accumulated gradients, sent from hooks during backward",
          "[unit][distributed]") {
  auto pair = std::make_shared<MirroredPair>();
  set_collectives(pair);
  torch::manual_seed(0);
  torch::nn::Sequential net(torch::nn::Linear(6, 8), torch::nn::Tanh(), torch::nn::Linear(8, 3));
  torch::nn::Linear unused(2, 2);  // never in a graph: keeps no gradient
  // Registered first, so sent last: its bucket waits for the end of backward, the others do not.
  std::vector<at::Tensor> params = unused->parameters();
  for (const auto& p : net->parameters()) params.push_back(p);
  const at::Tensor x1 = torch::randn({4, 6}), x2 = torch::randn({4, 6});
  // The reference: plain accumulation of two micro-batches, no reducer.
  for (const auto& p : params) p.mutable_grad() = at::Tensor();
  net->forward(x1).square().sum().backward();
  net->forward(x2).square().sum().backward();
  std::vector<at::Tensor> expected;
  for (const auto& p : net->parameters()) expected.push_back(p.grad().clone());

  for (bool overlap : {true, false}) {
    INFO("overlap " << overlap);
    for (const auto& p : params) p.mutable_grad() = at::Tensor();
    pair->calls = 0;
    GradientReducer reducer(params, /*bucket_mb=*/20.0 * 4 / (1024 * 1024), overlap);  // 20 floats a bucket
    CHECK(reducer.buckets().size() > 1);
    reducer.begin_backward(false);
    net->forward(x1).square().sum().backward();
    CHECK(pair->calls == 0);  // nothing is sent before the last micro-batch
    reducer.begin_backward(true);
    net->forward(x2).square().sum().backward();
    if (overlap) CHECK(pair->calls > 0);  // buckets left during backward
    reducer.finish();
    const auto got = net->parameters();
    for (size_t i = 0; i < expected.size(); ++i) CHECK(torch::allclose(got[i].grad(), expected[i], 1e-6, 1e-7));
    for (const auto& p : unused->parameters()) CHECK_FALSE(p.grad().defined());
  }
  set_collectives(nullptr);
}

TEST_CASE("The gradient reducer refuses a bad bucket size, no trainable parameter, mixed dtypes",
          "[unit][distributed]") {
  auto error = [](std::vector<at::Tensor> params, double bucket_mb) -> std::string {
    try {
      GradientReducer reducer(std::move(params), bucket_mb, true);
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  };
  const at::Tensor w = torch::zeros({3}, torch::requires_grad());
  CHECK_THAT(error({w}, 0), Catch::Contains("distributed.bucket_mb must be positive, got 0"));
  CHECK_THAT(error({torch::zeros({3})}, 25), Catch::Contains("the model has no trainable parameters"));
  const at::Tensor d = torch::zeros({3}, torch::dtype(torch::kDouble).requires_grad(true));
  CHECK_THAT(error({w, d}, 25), Catch::Contains("parameters of several dtypes or devices") &&
                                    Catch::Contains("Double") && Catch::Contains("Float"));
  CHECK(error({w, torch::zeros({2}, torch::requires_grad())}, 25).empty());
}
