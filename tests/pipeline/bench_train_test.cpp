#include "pipeline/bench_train.h"

#include "tests/test_support.h"

#include <string>

using namespace egom2p;
using namespace egom2p::pipeline;

TEST_CASE("bench train: timed steps of the config's model on full budgets of random tokens", "[unit][pipeline]") {
  const Config config = load_config(std::string(EGOM2P_SOURCE_DIR) + "/configs/pretrain/tiny.yaml",
                                    {"model.dim=32", "model.heads=2", "model.encoder_layers=1",
                                     "model.decoder_layers=1", "sampler.input_budget=16", "sampler.target_budget=12"});
  TrainBenchRequest request;
  request.steps = 2;
  request.warmup = 1;
  request.batch = 3;
  request.precisions = {"fp32"};
  const TrainBenchResult r = bench_training(config, request);
  CHECK(r.model.dim == 32);
  CHECK(r.batch == 3);
  CHECK(r.input_budget == 16);
  CHECK(r.target_budget == 12);
  CHECK(r.parameters > 0);
  CHECK(r.samples_per_s > 0);
  REQUIRE(r.precisions.size() == 1);
  const PrecisionResult& p = r.precisions[0];
  CHECK(p.precision == "fp32");
  CHECK(p.peak_gflops > 0);
  // Two timed steps of 3 samples, each filling its 16 input and 12 target tokens.
  CHECK(p.timing.tokens == 2 * 3 * (16 + 12));
  CHECK(p.timing.seconds > 0);
  CHECK(p.timing.flops > 0);
}
