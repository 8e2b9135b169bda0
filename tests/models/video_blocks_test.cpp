#include "framework/training/autocast_scope.h"
#include "models/causal_conv3d.h"
#include "models/haar_patcher.h"
#include "models/ssim.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p::models;

TEST_CASE("haar: the inverse reconstructs the input, frame counts", "[unit][haar]") {
  torch::manual_seed(0);
  for (const int64_t t : {1, 5, 9, 16, 17}) {
    const at::Tensor x = torch::rand({2, 3, t, 16, 24}, torch::kDouble) * 2 - 1;
    const at::Tensor p = haar_patch(x, 2);
    CHECK(p.sizes() == at::IntArrayRef({2, 192, 1 + (t - 1 + 3) / 4, 4, 6}));
    CHECK(haar_frames(t, 2) == p.size(2));
    const at::Tensor back = haar_unpatch(p, 2);
    CHECK(back.size(2) == 4 * p.size(2) - 3);
    CHECK(torch::allclose(back.narrow(2, 0, t), x, 1e-12, 1e-12));
    // Orthonormal up to the 1/(2 sqrt 2) per level: energy scales by 1/8 per level.
    if (t % 4 == 1)
      CHECK(p.pow(2).sum().item<double>() * 64 ==
            Approx(torch::cat({x.narrow(2, 0, 1).expand({-1, -1, 3, -1, -1}), x}, 2).pow(2).sum().item<double>())
                .epsilon(1e-9));
  }
}

TEST_CASE("haar: a constant video has energy only in the low band", "[unit][haar]") {
  const at::Tensor p = haar_patch(torch::full({1, 1, 5, 8, 8}, 0.5), 1);
  CHECK(p.size(1) == 8);
  CHECK(p.narrow(1, 1, 7).abs().max().item<float>() < 1e-6f);
  // L along 3 axes: 0.5 * (sqrt 2)^3 / (2 sqrt 2) = 0.5.
  CHECK(p.select(1, 0).sub(0.5).abs().max().item<float>() < 1e-6f);
}

TEST_CASE("causal conv: output frame k ignores frames after k", "[unit][causal]") {
  torch::manual_seed(1);
  FactorizedConv3d conv(2, 3);
  CausalResBlock block(3, 4);
  VideoAttention temporal(4, /*temporal=*/true);
  torch::NoGradGuard g;
  const at::Tensor x = torch::randn({1, 6, 5, 5, 2});  // [B, T, H, W, C]
  const at::Tensor y = temporal(block(conv(x)));
  CHECK(y.sizes() == at::IntArrayRef({1, 6, 5, 5, 4}));
  for (int64_t k = 0; k < 5; ++k) {
    at::Tensor x2 = x.clone();
    x2.narrow(1, k + 1, 6 - k - 1).normal_();
    const at::Tensor y2 = temporal(block(conv(x2)));
    CHECK(torch::allclose(y2.narrow(1, 0, k + 1), y.narrow(1, 0, k + 1), 1e-5, 1e-6));
    CHECK_FALSE(torch::allclose(y2.narrow(1, k + 1, 1), y.narrow(1, k + 1, 1), 1e-3, 1e-3));
  }
}

TEST_CASE("causal conv: the temporal part equals Conv3d (3,1,1) on a front-padded clip", "[unit][causal]") {
  torch::manual_seed(3);
  CausalTimeConv conv(3, 2);
  torch::NoGradGuard g;
  const at::Tensor x = torch::randn({2, 3, 5, 4, 4});  // [B, C, T, H, W]
  const at::Tensor padded = torch::cat({x.narrow(2, 0, 1), x.narrow(2, 0, 1), x}, 2);
  const at::Tensor w = conv->named_parameters()["weight"];                 // [k, in, out]
  const at::Tensor w3 = w.permute({2, 1, 0}).unsqueeze(-1).unsqueeze(-1);  // [out, in, k, 1, 1]
  const at::Tensor expect = torch::conv3d(padded, w3, conv->named_parameters()["bias"]);
  const at::Tensor got = from_channels_last_video(conv(to_channels_last_video(x)));
  CHECK(torch::allclose(got, expect, 1e-5, 1e-5));
}

TEST_CASE("frame norm: zero mean and unit variance per frame", "[unit][causal]") {
  FrameNorm norm(3);
  const at::Tensor x = torch::randn({2, 4, 5, 5, 3}) * 3 + torch::arange(4).view({1, 4, 1, 1, 1});
  const at::Tensor y = norm(x).reshape({8, -1});
  CHECK(y.mean(1).abs().max().item<float>() < 1e-5f);
  CHECK(y.var(1, false).sub(1).abs().max().item<float>() < 1e-3f);
}

TEST_CASE("spatial down/up-sampling halve and double H and W", "[unit][causal]") {
  SpatialDownsample down(4);
  SpatialUpsample up(4);
  const at::Tensor x = torch::randn({2, 3, 8, 12, 4});
  CHECK(down(x).sizes() == at::IntArrayRef({2, 3, 4, 6, 4}));
  CHECK(up(x).sizes() == at::IntArrayRef({2, 3, 16, 24, 4}));
}

TEST_CASE("ssim: identical images give 1, a known value for a constant offset", "[unit][ssim]") {
  torch::manual_seed(2);
  const at::Tensor a = torch::rand({2, 3, 16, 16}, torch::kDouble);
  CHECK(ssim(a, a, 1.0).sub(1).abs().max().item<double>() < 1e-12);
  // Adding c leaves variances and covariance unchanged; only the luminance term moves:
  // (2 u (u + c) + C1) / (u^2 + (u + c)^2 + C1) for a constant image u.
  const at::Tensor flat = torch::full({1, 1, 12, 12}, 0.4, torch::kDouble);
  const double c1 = 1e-4, u = 0.4, c = 0.1;
  CHECK(ssim(flat, flat + c, 1.0).item<double>() == Approx((2 * u * (u + c) + c1) / (u * u + (u + c) * (u + c) + c1)));
  CHECK(ssim(a, a.flip(3), 1.0).max().item<double>() < 0.5);
  CHECK_THROWS_WITH(ssim(torch::zeros({1, 1, 8, 8}), torch::zeros({1, 1, 8, 8}), 1.0),
                    Catch::Contains("at least 11x11"));
}

TEST_CASE("ssim: computed in fp32 inside a bf16 autocast, for bf16 images too", "[unit][ssim]") {
  torch::manual_seed(4);
  const at::Tensor a = torch::rand({2, 3, 32, 32}), b = (a + 0.05 * torch::randn({2, 3, 32, 32})).clamp(0, 1);
  const at::Tensor reference = ssim(a, b, 1.0);
  egom2p::AutocastScope bf16(true);
  const at::Tensor s = ssim(a.to(at::kBFloat16), b.to(at::kBFloat16), 1.0);
  CHECK(s.scalar_type() == at::kFloat);
  // Only the images' own bf16 rounding remains (~0.4 %), not the cancellation of bf16 variances.
  CHECK(s.sub(reference).abs().max().item<double>() < 0.01);
  CHECK(ssim(a, a, 1.0).sub(1).abs().max().item<double>() < 1e-6);
}
