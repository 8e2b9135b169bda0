#include "models/sequence_vqvae.h"
#include "framework/runtime/error.h"
#include "framework/training/autocast_scope.h"
#include "tests/models/vqvae_fixtures.h"
#include "tests/test_support.h"

#include <torch/torch.h>

#include <cmath>

using namespace egom2p::models;
using namespace egom2p::models::test;

TEST_CASE("sequence VQ-VAE: a normalization of another size or a non-positive std is refused", "[unit][vqvae]") {
  SequenceVqVae m(tiny());
  const int64_t c = m.options().channels;
  CHECK_THROWS_WITH(m.set_normalization(torch::zeros({c}), torch::zeros({c})),
                    Catch::Contains("normalization std must be positive"));
  CHECK_THROWS_AS(m.set_normalization(torch::zeros({c + 1}), torch::ones({c + 1})), egom2p::UsageError);
  CHECK_NOTHROW(m.set_normalization(torch::zeros({c}), torch::ones({c})));
}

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

TEST_CASE("sequence VQ-VAE: code vectors are the unit-norm codes the quantizer assigns by", "[unit][vqvae]") {
  SequenceVqVae m(tiny());
  const at::Tensor v = m.code_vectors();
  REQUIRE(v.sizes() == torch::IntArrayRef({64, m.quantizer()->options().dim}));
  CHECK(at::allclose(v.norm(2, 1), torch::ones({64}), 0, 1e-5));
  // A latent equal to code k's vector is assigned code k.
  CHECK(m.quantizer()->assign(v * 3.0).equal(torch::arange(64, torch::kLong)));
}

TEST_CASE("sequence VQ-VAE: code_dim sets the code space of the quantizer and the latents", "[unit][vqvae]") {
  SequenceVqVaeOptions o = tiny();
  o.config.code_dim = 7;
  SequenceVqVae m(o);
  m.eval();
  CHECK(m.code_vectors().sizes() == torch::IntArrayRef({64, 7}));
  const auto x = trajectories(2, 3);
  CHECK(m.quantizer()->options().dim == 7);
  CHECK(m.decode(m.encode(x, {})).sizes() == x.sizes());
}

TEST_CASE("sequence VQ-VAE: the codebook is updated only before codebook_updates_until", "[unit][vqvae]") {
  SequenceVqVaeOptions o = tiny();
  o.config.codebook_updates_until = 0.9;
  SequenceVqVae m(o);
  m.train();
  m.set_training_progress(0.0);
  CHECK(m.quantizer()->updates_codebook());
  m.set_training_progress(0.8999);
  CHECK(m.quantizer()->updates_codebook());
  m.set_training_progress(0.9);
  CHECK_FALSE(m.quantizer()->updates_codebook());
  // Every code starts dead (usage 0): a step in the last tenth re-seeds none and moves none.
  const at::Tensor before = m.quantizer()->codebook().clone();
  CHECK(m.loss(trajectories(4, 1), {}).stats.at("codes_replaced") == 0.0);
  CHECK(torch::equal(m.quantizer()->codebook(), before));
  m.set_training_progress(0.5);
  CHECK(m.loss(trajectories(4, 1), {}).stats.at("codes_replaced") > 0.0);
}

TEST_CASE("masked MSE ignores invalid entries, NaN included", "[unit][vqvae]") {
  auto y = torch::zeros({1, 4, 2});
  auto p = torch::zeros({1, 4, 2});
  p[0][1] = 1.0;            // valid error
  p[0][3] = std::nanf("");  // invalid garbage
  y[0][3] = std::nanf("");
  auto m = torch::tensor({{1, 1, 1, 0}}).to(torch::kBool);
  CHECK(masked_mse(p, y, m).item<float>() == Approx(2.0 / 6));
}

TEST_CASE("sequence VQ-VAE under bf16 autocast: latents, quantizer and losses stay fp32", "[unit][vqvae]") {
  // tokenizer.train_precision bf16 runs the forward under autocast. The quantizer's commitment
  // and straight-through sum, and the reconstruction loss, computed on bf16 latents drove the
  // gaze tokenizer's loss from 0.3 to 24 by step 416; in fp32 they train as fp32 does.
  SequenceVqVae m(tiny());
  m.train();
  const auto x = trajectories(4, 3);
  egom2p::AutocastScope bf16(true);
  const auto f = m.forward(x, {});
  CHECK(f.quantizer.quantized.scalar_type() == torch::kFloat);
  CHECK(f.quantizer.commitment.scalar_type() == torch::kFloat);
  CHECK(f.reconstruction.scalar_type() == torch::kFloat);
  CHECK(m.loss(x, {}).total.scalar_type() == torch::kFloat);
}

namespace {
// A coding that is easy to see through: time reversed and doubled.
class ReversedDoubled final : public SignalCoding {
 public:
  torch::Tensor to_coded(const torch::Tensor& x) const override { return 2 * x.flip({1}); }
  torch::Tensor from_coded(const torch::Tensor& y) const override { return (y / 2).flip({1}); }
};
}  // namespace

TEST_CASE(
    "sequence VQ-VAE with a signal coding: the encoder, the loss and the normalization see the coded "
    "signal, and decode returns the signal",
    "[unit][vqvae]") {
  const auto coding = std::make_shared<ReversedDoubled>();
  SequenceVqVaeOptions o = tiny();
  torch::manual_seed(5);
  SequenceVqVae plain(o);
  o.coding = coding;
  torch::manual_seed(5);
  SequenceVqVae coded(o);
  plain.eval(), coded.eval();
  const auto x = trajectories(6, 2);
  const auto tokens = coded.encode(x, {});
  CHECK(torch::equal(tokens, plain.encode(coding->to_coded(x), {})));
  CHECK_FALSE(torch::equal(tokens, plain.encode(x, {})));  // the coding changes what is coded
  CHECK(torch::allclose(coded.decode(tokens), coding->from_coded(plain.decode(tokens))));
  CHECK(coded.loss(x, {}).total.item<double>() == Approx(plain.loss(coding->to_coded(x), {}).total.item<double>()));
  coded.fit_normalization(x, {});
  plain.fit_normalization(coding->to_coded(x), {});
  CHECK(torch::allclose(coded.decode(tokens), coding->from_coded(plain.decode(tokens))));
}

TEST_CASE("sequence VQ-VAE: signal_weight adds the decoded signal's MSE, and needs a coding", "[unit][vqvae]") {
  SequenceVqVaeOptions o = tiny();
  o.config.signal_weight = 3;
  CHECK_THROWS_WITH(SequenceVqVae(o), Catch::Contains("only a modality that codes something other than its signal"));
  o.coding = std::make_shared<ReversedDoubled>();
  SequenceVqVae m(o);
  m.eval();
  const auto x = trajectories(4, 7);
  const egom2p::TokenizerLoss l = m.loss(x, {});
  const auto f = m.forward(x, {});
  const double signal = torch::mse_loss(o.coding->from_coded(f.reconstruction), x).item<double>();
  CHECK(l.stats.at("signal") == Approx(signal));
  CHECK(l.total.item<double>() == Approx(l.reconstruction.item<double>() + l.commitment.item<double>() + 3 * signal));
}
