// Slow (label `slow`, budget ~30 s on 2 cores): a short real training of the VQ-VAE.
#include "framework/runtime/runtime.h"
#include "framework/training/autocast_scope.h"
#include "models/sequence_vqvae.h"
#include "tests/models/vqvae_fixtures.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p::models;
using namespace egom2p::models::test;

namespace {
// 200 AdamW steps on fresh trajectories, the forward and loss under bf16 autocast or not.
void train_briefly(SequenceVqVae& m, bool bf16) {
  torch::optim::AdamW opt(m.parameters(), torch::optim::AdamWOptions(3e-3).betas({0.9, 0.95}).weight_decay(0.0));
  m.train();
  for (int step = 0; step < 200; ++step) {
    const auto x = trajectories(32, 100 + step);
    egom2p::AutocastScope autocast(bf16);
    const auto l = m.loss(x, {});
    opt.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(m.parameters(), 1.0);
    opt.step();
  }
  m.eval();
}

double tokenized_mse(SequenceVqVae& m, const at::Tensor& x) {
  torch::NoGradGuard g;
  return torch::mse_loss(m.decode(m.encode(x, {})), x).item<double>();
}
}  // namespace

TEST_CASE("a tiny VQ-VAE trained briefly reconstructs trajectories far better than their mean", "[unit][vqvae]") {
  egom2p::tune_allocator();  // as egom2p does at start-up: no mmap churn of the step's tensors
  SequenceVqVae m(tiny());
  train_briefly(m, /*bf16=*/false);
  const auto x = trajectories(256, 7);
  const double mse = tokenized_mse(m, x);
  const double baseline = torch::mse_loss(x.mean(0, true).expand_as(x), x).item<double>();
  INFO("tokenized MSE " << mse << " vs mean-trajectory MSE " << baseline << ", live codes "
                        << m.quantizer()->live_fraction());
  CHECK(mse < 0.2 * baseline);  // a few seconds of training; real budgets go much further
  CHECK(m.quantizer()->live_fraction() > 0.5);

  // tokenizer.train_precision bf16: the same training under autocast (the quantizer and the
  // losses in fp32) reaches the same bound.
  SequenceVqVae b(tiny());
  train_briefly(b, /*bf16=*/true);
  const double bf16_mse = tokenized_mse(b, x);
  INFO("bf16-trained: tokenized MSE " << bf16_mse << ", live codes " << b.quantizer()->live_fraction());
  CHECK(bf16_mse < 0.2 * baseline);
  CHECK(b.quantizer()->live_fraction() > 0.5);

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
