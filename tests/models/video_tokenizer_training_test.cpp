// Slow (label `slow`, budget ~40 s on 2 cores): a short real training of a small video tokenizer.
#include "framework/runtime/runtime.h"
#include "models/video_tokenizer.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p;
using namespace egom2p::models;

namespace {
// Generated clips: coloured stripes drifting across the frame (a slow camera pan) under fading
// light, 16 frames of 32 x 32 in [-1, 1]; every clip draws its colours, stripe frequency and
// direction, drift speed and fade. The motion makes the mean frame a poor reconstruction.
at::Tensor drifting_stripes(int64_t n, uint64_t seed) {
  auto gen = at::detail::createCPUGenerator(seed);
  const at::Tensor u = at::rand({n, 10}, gen);
  auto col = [&](int64_t i) { return u.select(1, i).view({n, 1, 1, 1, 1}); };
  const at::Tensor ys = at::linspace(0, 1, 32).view({1, 1, 1, 32, 1}),
                   xs = at::linspace(0, 1, 32).view({1, 1, 1, 1, 32});
  const at::Tensor t = at::arange(16).to(at::kFloat).view({1, 16, 1, 1, 1}) / 15;
  const double two_pi = 6.283185307179586;
  const at::Tensor angle = col(0) * two_pi, freq = 1 + col(1) * 1.5, speed = (col(2) - 0.5) * 2;
  const at::Tensor phase = (xs * at::cos(angle) + ys * at::sin(angle)) * freq + speed * t;  // [n, 16, 1, 32, 32]
  const at::Tensor stripes = 0.5 + 0.5 * at::sin(two_pi * phase);
  at::Tensor video = at::cat({col(3) + (col(4) - col(3)) * stripes, col(5) + (col(6) - col(5)) * stripes,
                              col(7) + (col(8) - col(7)) * stripes},
                             2);
  video = video * (1 + (col(9) - 0.5) * 0.8 * (t - 0.5));
  return (video * 2 - 1).clamp(-1, 1);
}

// The tiny profile's rgb tokenizer at 32 x 32 (grid 5 x 4 x 4).
VideoTokenizerOptions small_rgb() {
  VideoTokenizerOptions o;
  o.channels = 3;
  o.height = 32;
  o.width = 32;
  o.config = VideoTokenizerConfig::for_profile(Profile::kTiny);
  return o;
}
}  // namespace

TEST_CASE("a small video tokenizer trained briefly on a few clips reconstructs them far better than their mean frame",
          "[unit][video_tokenizer]") {
  tune_allocator();
  torch::manual_seed(0);
  VideoTokenizerOptions o = small_rgb();
  o.config.channels = 16;
  o.config.decoder_blocks = 1;
  VideoTokenizer tok(o);
  REQUIRE(tok.grid() == std::vector<int64_t>{5, 4, 4});
  torch::optim::AdamW opt(tok.parameters(), torch::optim::AdamWOptions(1e-3).betas({0.9, 0.95}).weight_decay(0.0));
  tok.train();
  const at::Tensor x = drifting_stripes(4, 7);  // a few clips, trained on and reconstructed
  for (int step = 0; step < 250; ++step) {
    const auto l = tok.loss(x, {});
    opt.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(tok.parameters(), 1.0);
    opt.step();
  }
  tok.eval();
  torch::NoGradGuard g;
  const at::Tensor tokens = tok.encode(x, {});
  const at::Tensor rec = tok.decode(tokens);
  const double mse = (rec - x).pow(2).mean().item<double>();
  // The baseline: each clip's mean frame, repeated (design.md §11's mean-frame baseline).
  const double baseline = (x.mean(1, true).expand_as(x) - x).pow(2).mean().item<double>();
  const double used = static_cast<double>(std::get<0>(at::_unique(tokens)).numel());
  INFO("tokenized MSE " << mse << " vs mean-frame MSE " << baseline << ", codes used " << used);
  CHECK(mse < 0.5 * baseline);
  CHECK(used > 20);

  // save -> load reproduces the tokens exactly.
  egom2p::test::TempDir dir;
  {
    torch::serialize::OutputArchive out;
    tok.save(out);
    out.save_to((dir / "tok.pt").string());
  }
  VideoTokenizer again(o);
  torch::serialize::InputArchive in;
  in.load_from((dir / "tok.pt").string());
  again.load(in);
  again.eval();
  CHECK(again.encode(x, {}).equal(tokens));
}

TEST_CASE("the cells network trained briefly reconstructs coloured clips far better than their mean frame, colour kept",
          "[unit][video_tokenizer]") {
  tune_allocator();
  torch::manual_seed(0);
  VideoTokenizerOptions o = small_rgb();
  o.config.network = "cells";
  o.config.cell_hidden = 128;
  o.config.ssim_weight = 0;
  VideoTokenizer tok(o);
  torch::optim::AdamW opt(tok.parameters(), torch::optim::AdamWOptions(1e-3).betas({0.9, 0.95}).weight_decay(0.0));
  tok.train();
  const at::Tensor x = drifting_stripes(4, 7);
  for (int step = 0; step < 300; ++step) {
    const auto l = tok.loss(x, {});
    opt.zero_grad();
    l.total.backward();
    opt.step();
  }
  tok.eval();
  torch::NoGradGuard g;
  const at::Tensor rec = tok.decode(tok.encode(x, {}));
  const double mse = (rec - x).pow(2).mean().item<double>();
  const double baseline = (x.mean(1, true).expand_as(x) - x).pow(2).mean().item<double>();
  // Colour: the spread between a pixel's channels (max - min), which a grey reconstruction loses.
  const auto chroma = [](const at::Tensor& v) {
    return (std::get<0>(v.max(2)) - std::get<0>(v.min(2))).mean().item<double>();
  };
  INFO("tokenized MSE " << mse << " vs mean-frame MSE " << baseline << "; chroma " << chroma(rec) << " of "
                        << chroma(x));
  CHECK(mse < 0.5 * baseline);
  CHECK(chroma(rec) > 0.7 * chroma(x));
}
