#include "models/fsq_quantizer.h"
#include "tests/test_support.h"

#include <torch/torch.h>

using namespace egom2p::models;

TEST_CASE("fsq: index -> code -> index round trip over every index of both level sets", "[unit][fsq]") {
  for (const std::vector<int64_t>& levels :
       {std::vector<int64_t>{8, 8, 8, 5, 5, 5}, std::vector<int64_t>{8, 5, 5, 5}}) {
    FsqQuantizer q(levels);
    const at::Tensor all = torch::arange(q->codebook_size(), torch::kLong);
    const at::Tensor codes = q->codes_of(all);
    CHECK(codes.abs().max().item<float>() <= 1.0f);
    CHECK(q->indices_of(codes).equal(all));
    // Quantizing a code's own pre-image gives the code back: atanh inverts the bound.
    const at::Tensor half_width = torch::tensor(std::vector<float>(levels.begin(), levels.end())).div(2).floor();
    const at::Tensor half_l = (torch::tensor(std::vector<float>(levels.begin(), levels.end())) - 1) * (1 + 1e-3) / 2;
    const at::Tensor offset =
        torch::tensor(std::vector<float>(levels.begin(), levels.end())).remainder(2).eq(0).to(torch::kFloat) * 0.5;
    const at::Tensor z = torch::atanh((codes * half_width + offset) / half_l) - torch::atanh(offset / half_l);
    const auto out = q->forward(z);
    CHECK(out.indices.equal(all));
    CHECK(torch::allclose(out.codes, codes, 1e-5, 1e-5));
  }
}

TEST_CASE("fsq: the check values of design.md §5.2", "[unit][fsq]") {
  FsqQuantizer q(std::vector<int64_t>{8, 8, 8, 5, 5, 5});
  CHECK(q->codebook_size() == 64000);
  CHECK(q->forward(torch::zeros({6})).indices.item<int64_t>() == 32036);
  CHECK(q->forward(torch::tensor({1.0f, -1.0f, 0.5f, -0.5f, 2.0f, -2.0f})).indices.item<int64_t>() == 11086);
}

TEST_CASE("fsq: straight-through gradient of the rounding", "[unit][fsq]") {
  FsqQuantizer q(std::vector<int64_t>{8, 5});
  const at::Tensor z = torch::tensor({{0.3f, -0.7f}, {1.5f, 0.1f}}).requires_grad_(true);
  q->forward(z).codes.sum().backward();
  // d code / dz = d bound / dz / (L // 2) = half_l (1 - tanh^2(z + shift)) / (L // 2): rounding passes 1.
  const double h8 = 7 * 1.001 / 2, h5 = 4 * 1.001 / 2, s8 = std::atanh(0.5 / h8);
  const at::Tensor zd = z.detach().to(torch::kDouble);
  const at::Tensor expect = torch::stack(
      {h8 * (1 - torch::tanh(zd.select(1, 0) + s8).pow(2)) / 4, h5 * (1 - torch::tanh(zd.select(1, 1)).pow(2)) / 2}, 1);
  CHECK(torch::allclose(z.grad().to(torch::kDouble), expect, 1e-5, 1e-6));
}

TEST_CASE("fsq: tokens outside the codebook are refused", "[unit][fsq]") {
  FsqQuantizer q(std::vector<int64_t>{8, 5, 5, 5});
  CHECK_THROWS_WITH(q->codes_of(torch::tensor({1000}, torch::kLong)), Catch::Contains("outside [0, 1000)"));
  CHECK_THROWS_WITH(FsqQuantizer(std::vector<int64_t>{8, 1}), Catch::Contains("at least 2"));
  // Latents with another channel count than the levels.
  CHECK_THROWS_WITH(q->forward(torch::zeros({2, 3})), Catch::Contains("fsq: expected [..., 4] latents"));
}
