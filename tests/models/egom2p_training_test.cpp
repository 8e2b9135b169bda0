// Slow (label `slow`, budget ~40 s on 2 cores): EgoM2P training on the shared trainer — overfitting
// one batch, and exact resumption.
#include "framework/runtime/runtime.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/tokens/sample_stream.h"
#include "framework/training/trainer.h"
#include "models/egom2p_model.h"
#include "models/sincos_posemb.h"
#include "tests/models/pattern_source.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p;
using namespace egom2p::models;

namespace {

using egom2p::test::PatternSource;

EgoM2P model(int64_t seed) {
  torch::manual_seed(static_cast<uint64_t>(seed));
  EgoM2PConfig c;
  c.dim = 48;
  c.encoder_layers = c.decoder_layers = 2;
  c.heads = 4;
  return EgoM2P(c, std::vector<ModalitySpec>{{"vid", 16, sincos_3d(2, 2, 2, 48)}, {"seq", 16, sincos_1d(6, 48)}});
}

SamplerConfig sampler_config() {
  SamplerConfig s;
  s.input_budget = 8;
  s.target_budget = 6;
  return s;
}

TrainConfig train_config(int64_t steps) {
  TrainConfig t;
  t.steps = steps;
  t.batch_size = 8;
  t.base_lr = 3e-3 * 256 / 8;
  t.warmup_steps = 5;
  t.beta2 = 0.99;
  t.log_every = 5;
  t.checkpoint_every = 1000;
  t.tensorboard = false;
  return t;
}

}  // namespace

TEST_CASE("EgoM2P: a tiny model overfits one fixed batch", "[unit][egom2p_training]") {
  tune_allocator();
  const PatternSource source;
  const DirichletSampler sampler(sampler_config());
  const SampleStream stream(source, sampler, 1);
  const TokenBatch fixed = stream.batch(0, 8);
  EgoM2P m = model(1);
  egom2p::test::TempDir dir;
  Trainer trainer(train_config(150), *m, dir.path().string());
  const double first = m->forward(fixed).loss.item<double>();
  const TrainResult r = trainer.fit(
      [&](int64_t, int64_t) {
        return LossTerms{m->forward(fixed).loss, {}, 0};
      },
      {}, false);
  INFO("loss " << first << " -> " << r.last_train.at("loss"));
  CHECK(first > 2.0);  // ~ln 16 at the start
  CHECK(r.last_train.at("loss") < 0.05);
}

TEST_CASE("EgoM2P: 2N steps equal N steps, resume, N steps (fp32)", "[unit][egom2p_training]") {
  const PatternSource source;
  const DirichletSampler sampler(sampler_config());
  const SampleStream stream(source, sampler, 5);
  auto step_fn = [&](EgoM2P& m) {
    return [&](int64_t step, int64_t) { return LossTerms{m->forward(stream.batch(step, 8)).loss, {}, 0}; };
  };
  egom2p::test::TempDir a, b;
  EgoM2P full = model(2);
  Trainer ta(train_config(20), *full, a.path().string());
  const TrainResult ra = ta.fit(step_fn(full), {}, false);

  EgoM2P half = model(2);
  {
    // The same 20-step schedule, stopped after step 10 as Ctrl-C would (a final checkpoint).
    Trainer tb(train_config(20), *half, b.path().string());
    auto inner = step_fn(half);
    const TrainResult rb = tb.fit(
        [&](int64_t step, int64_t micro) {
          if (step == 9) request_stop();
          return inner(step, micro);
        },
        {}, false);
    clear_stop_request();
    REQUIRE(rb.interrupted);
    REQUIRE(rb.steps_done == 10);
  }
  EgoM2P resumed = model(99);  // other initial weights: all of them must come from the checkpoint
  Trainer tc(train_config(20), *resumed, b.path().string());
  REQUIRE(tc.resume() == std::optional<int64_t>(10));
  const TrainResult rc = tc.fit(step_fn(resumed), {}, false);
  CHECK(rc.last_train.at("loss") == ra.last_train.at("loss"));
  const auto pa = full->parameters(), pc = resumed->parameters();
  REQUIRE(pa.size() == pc.size());
  for (size_t i = 0; i < pa.size(); ++i) CHECK(at::equal(pa[i], pc[i]));
}
