#include "models/cosine_quantizer.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p::models;

namespace {
CosineQuantizer hand_made(double decay = 0.5) {
  CosineQuantizerOptions o;
  o.codebook_size = 3;
  o.dim = 2;
  o.decay = decay;
  o.dead_threshold = 0.5;
  CosineQuantizer q(o);
  torch::NoGradGuard g;
  q->codebook().copy_(torch::tensor({{1.0f, 0.0f}, {0.0f, 2.0f}, {-1.0f, 0.0f}}));  // code 1 not normalized
  q->cluster_size().fill_(10);
  return q;
}
}  // namespace

TEST_CASE("cosine quantizer: assignment by cosine similarity on a hand-made codebook", "[unit][quantizer]") {
  auto q = hand_made();
  q->eval();
  const auto z = torch::tensor({{0.9f, 0.1f}, {0.1f, 5.0f}, {-3.0f, 0.5f}, {0.2f, 0.1f}});
  const QuantizerOutput out = q->forward(z);
  CHECK(out.indices.equal(torch::tensor({0, 1, 2, 0}, torch::kLong)));
  // The codes are l2-normalized: code 1 is (0, 1) although stored as (0, 2).
  CHECK(torch::allclose(q->lookup(torch::tensor({1}, torch::kLong)), torch::tensor({{0.0f, 1.0f}})));
  CHECK(out.usage == Approx(1.0));
  CHECK(q->codebook()[1][1].item<float>() == 2.0f);  // eval mode leaves the codebook alone
}

TEST_CASE("cosine quantizer: one EMA step equals the hand-computed update", "[unit][quantizer]") {
  auto q = hand_made(0.5);
  q->train();
  // Two latents on code 0 (normalized (0.8, 0.6) and (1, 0)), one on code 1.
  const auto z = torch::tensor({{4.0f, 3.0f}, {2.0f, 0.0f}, {0.0f, 7.0f}});
  const QuantizerOutput out = q->forward(z);
  CHECK(out.indices.equal(torch::tensor({0, 0, 1}, torch::kLong)));
  // m_0 = l2n(((0.8, 0.6) + (1, 0)) / 2) = l2n(0.9, 0.3); E_0 = 0.5 (1, 0) + 0.5 m_0.
  const double nx = 0.9 / std::sqrt(0.9), ny = 0.3 / std::sqrt(0.9);
  CHECK(q->codebook()[0][0].item<double>() == Approx(0.5 + 0.5 * nx));
  CHECK(q->codebook()[0][1].item<double>() == Approx(0.5 * ny));
  // m_1 = (0, 1); E_1 = 0.5 (0, 2) + 0.5 (0, 1) = (0, 1.5). Code 2 was unused: unchanged.
  CHECK(q->codebook()[1][1].item<double>() == Approx(1.5));
  CHECK(q->codebook()[2][0].item<double>() == Approx(-1.0));
  // Usage EMA: 0.5 * 10 + 0.5 * (2, 1, 0).
  CHECK(q->cluster_size()[0].item<double>() == Approx(6.0));
  CHECK(q->cluster_size()[1].item<double>() == Approx(5.5));
  CHECK(q->cluster_size()[2].item<double>() == Approx(5.0));
  CHECK(out.codes_replaced == 0);
}

TEST_CASE("cosine quantizer: a dead code is replaced by a latent of the batch", "[unit][quantizer]") {
  auto q = hand_made(0.5);
  {
    torch::NoGradGuard g;
    q->cluster_size()[2] = 0.4;  // below the 0.5 threshold after another unused step
  }
  q->train();
  torch::manual_seed(0);
  const auto z = torch::tensor({{4.0f, 3.0f}, {0.0f, 7.0f}});
  const QuantizerOutput out = q->forward(z);
  CHECK(out.codes_replaced == 1);
  const auto code2 = q->codebook()[2];
  const bool is_latent =
      torch::allclose(code2, torch::tensor({0.8f, 0.6f})) || torch::allclose(code2, torch::tensor({0.0f, 1.0f}));
  CHECK(is_latent);
  CHECK(q->cluster_size()[2].item<double>() == Approx(0.5));  // reset to the threshold
}

TEST_CASE("cosine quantizer: a frozen codebook neither moves nor re-seeds, yet passes gradients", "[unit][quantizer]") {
  auto q = hand_made(0.5);
  {
    torch::NoGradGuard g;
    q->cluster_size()[2] = 0.4;  // dead after this step, were the codebook updated
  }
  q->train();
  q->set_update_codebook(false);
  const at::Tensor before = q->codebook().clone(), usage = q->cluster_size().clone();
  const auto z = torch::tensor({{4.0f, 3.0f}, {0.0f, 7.0f}}).requires_grad_(true);
  const QuantizerOutput out = q->forward(z);
  CHECK(out.codes_replaced == 0);
  CHECK(torch::equal(q->codebook(), before));
  CHECK(torch::equal(q->cluster_size(), usage));
  CHECK(out.indices.equal(torch::tensor({0, 1}, torch::kLong)));
  out.quantized.sum().backward();
  CHECK(torch::allclose(z.grad(), torch::ones_like(z)));  // straight-through as before
  q->set_update_codebook(true);                           // updated again: the EMA moves code 0, code 2 is re-seeded
  CHECK(q->forward(torch::tensor({{4.0f, 3.0f}, {0.0f, 7.0f}})).codes_replaced == 1);
  CHECK_FALSE(torch::equal(q->codebook()[0], before[0]));
}

TEST_CASE("cosine quantizer: straight-through gradient and commitment loss", "[unit][quantizer]") {
  auto q = hand_made();
  q->train();
  auto z = torch::tensor({{0.9f, 0.1f}, {0.2f, 3.0f}}).requires_grad_(true);
  const QuantizerOutput out = q->forward(z);
  out.quantized.sum().backward();
  CHECK(torch::allclose(z.grad(), torch::ones_like(z)));  // identity through the quantizer
  // The forward value is the code; the commitment loss pulls z toward it.
  CHECK(torch::allclose(out.quantized.detach()[0], torch::tensor({1.0f, 0.0f})));
  auto z2 = torch::tensor({{0.9f, 0.1f}}).requires_grad_(true);
  q->forward(z2).commitment.backward();
  CHECK(z2.grad()[0][0].item<float>() < 0);  // d/dz (z - 1)^2 < 0 for z < 1
  CHECK(z2.grad()[0][1].item<float>() > 0);
}

TEST_CASE("cosine quantizer: training on clustered data uses every code", "[unit][quantizer]") {
  CosineQuantizerOptions o;
  o.codebook_size = 16;
  o.dim = 8;
  o.decay = 0.9;
  torch::manual_seed(3);  // before the codebook's random init too: the run is fixed whatever ran before
  CosineQuantizer q(o);
  q->train();
  const auto centres =
      torch::nn::functional::normalize(torch::randn({16, 8}), torch::nn::functional::NormalizeFuncOptions().dim(1));
  double perplexity = 0;
  for (int step = 0; step < 60; ++step) {
    const auto which = torch::randint(16, {512}, torch::kLong);
    const auto z = centres.index_select(0, which) + 0.05 * torch::randn({512, 8});
    perplexity = q->forward(z).perplexity;
  }
  CHECK(q->live_fraction() > 0.9);
  CHECK(perplexity > 12);
}
