#include "framework/runtime.h"
#include "models/sequence_vqvae.h"
#include "tests/test_support.h"

#include <torch/torch.h>

#include <cmath>

using namespace egom2p::models;

namespace {

// Smooth camera-like streams: 9-D [6D rotation, translation] of a yawing, walking camera,
// relative to its first sample.
torch::Tensor trajectories(int64_t n, uint64_t seed) {
  torch::manual_seed(seed);
  const auto t = torch::arange(60, torch::kFloat).div(30).view({1, 60});
  const auto yaw_rate = torch::randn({n, 1}) * 0.8, speed = torch::rand({n, 1}) * 1.5, side = torch::randn({n, 1}) * 0.2;
  const auto yaw = yaw_rate * t;
  auto out = torch::zeros({n, 60, 9});
  out.select(2, 0) = torch::cos(yaw);   // r00
  out.select(2, 2) = -torch::sin(yaw);  // r20
  out.select(2, 4) = torch::ones_like(yaw);  // r11
  out.select(2, 6) = side * t;          // tx
  out.select(2, 7) = 0.02 * torch::sin(12 * t);  // bob
  out.select(2, 8) = speed * t;         // tz
  return out;
}

SequenceVqVaeOptions tiny() {
  SequenceVqVaeOptions o;
  o.channels = 9;
  o.config.dim = 64;
  o.config.num_layers = 2;
  o.config.num_heads = 4;
  o.config.codebook_size = 64;
  o.config.code_dim = 16;
  o.decay = 0.9;
  return o;
}

}  // namespace

TEST_CASE("sequence VQ-VAE: shapes, tokens in range, 60 samples -> 30 tokens", "[unit][vqvae]") {
  SequenceVqVae m(tiny());
  m.eval();
  const auto x = trajectories(4, 1);
  const auto tokens = m.encode(x, {});
  CHECK(tokens.sizes() == torch::IntArrayRef({4, 30}));
  CHECK(tokens.min().item<int64_t>() >= 0);
  CHECK(tokens.max().item<int64_t>() < 64);
  CHECK(m.decode(tokens).sizes() == x.sizes());
  CHECK(m.grid() == std::vector<int64_t>{30});
}

TEST_CASE("masked MSE ignores invalid entries, NaN included", "[unit][vqvae]") {
  auto y = torch::zeros({1, 4, 2});
  auto p = torch::zeros({1, 4, 2});
  p[0][1] = 1.0;                  // valid error
  p[0][3] = std::nanf("");        // invalid garbage
  y[0][3] = std::nanf("");
  auto m = torch::tensor({{1, 1, 1, 0}}).to(torch::kBool);
  CHECK(masked_mse(p, y, m).item<float>() == Approx(2.0 / 6));
}

TEST_CASE("a tiny VQ-VAE trained briefly reconstructs trajectories far better than their mean", "[unit][vqvae]") {
  egom2p::tune_allocator();  // as egom2p does at start-up: no mmap churn of the step's tensors
  SequenceVqVae m(tiny());
  torch::optim::AdamW opt(m.parameters(), torch::optim::AdamWOptions(3e-3).betas({0.9, 0.95}).weight_decay(0.0));
  m.train();
  for (int step = 0; step < 200; ++step) {
    const auto x = trajectories(32, 100 + step);
    const auto l = m.loss(x, {});
    opt.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(m.parameters(), 1.0);
    opt.step();
  }
  m.eval();
  torch::NoGradGuard g;
  const auto x = trajectories(256, 7);
  const auto rec = m.decode(m.encode(x, {}));
  const double mse = torch::mse_loss(rec, x).item<double>();
  const double baseline = torch::mse_loss(x.mean(0, true).expand_as(x), x).item<double>();
  INFO("tokenized MSE " << mse << " vs mean-trajectory MSE " << baseline << ", live codes " << m.quantizer()->live_fraction());
  CHECK(mse < 0.2 * baseline);  // a few seconds of training; real budgets go much further
  CHECK(m.quantizer()->live_fraction() > 0.5);

  // save -> load reproduces the tokens exactly.
  egom2p::test::TempDir dir;
  {
    torch::serialize::OutputArchive out;
    m.save(out);
    out.save_to((dir / "tok.pt").string());
  }
  SequenceVqVae n(tiny());
  torch::serialize::InputArchive in;
  in.load_from((dir / "tok.pt").string());
  n.load(in);
  n.eval();
  CHECK(n.encode(x, {}).equal(m.encode(x, {})));
}
