#include "models/attention.h"
#include "models/transformer_layers.h"
#include "tests/test_support.h"

#include <torch/torch.h>

#include <cmath>

using namespace egom2p::models;

namespace {
// [1, 1, n, d] from rows.
at::Tensor rows(std::vector<std::vector<float>> values) {
  std::vector<at::Tensor> r;
  for (auto& v : values) r.push_back(torch::tensor(v));
  return torch::stack(r).view({1, 1, static_cast<int64_t>(values.size()), -1});
}
}  // namespace

TEST_CASE("attention: weights are softmax of q.k / sqrt(d), by hand", "[unit][attention]") {
  // d = 4, q.k = [0, 2 ln 3]: scaled by 1/2 they are [0, ln 3], so the weights are [1/4, 3/4].
  const float l = static_cast<float>(std::log(3.0));
  const at::Tensor q = rows({{1, 0, 0, 0}});
  const at::Tensor k = rows({{0, 0, 0, 0}, {2 * l, 0, 0, 0}});
  const at::Tensor v = rows({{4, 0, 8, 0}, {0, 4, 0, 8}});
  const at::Tensor out = scaled_dot_product_attention(q, k, v, {});
  CHECK(torch::allclose(out.flatten(), torch::tensor({1.f, 3.f, 2.f, 6.f}), 1e-6, 1e-6));
}

TEST_CASE("attention: a blocked key is never seen, an empty row gives 0 and finite gradients", "[unit][attention]") {
  const at::Tensor q = rows({{0, 0}, {0, 0}}).requires_grad_();
  const at::Tensor k = rows({{0, 0}, {0, 0}});
  const at::Tensor v = rows({{1, 2}, {5, 6}});
  // Query 0 may see key 1 only; query 1 nothing at all.
  const at::Tensor allowed = torch::tensor({false, true, false, false}).view({1, 2, 2});
  const at::Tensor out = scaled_dot_product_attention(q, k, v, attention_mask(allowed));
  CHECK(torch::equal(out.flatten(), torch::tensor({5.f, 6.f, 0.f, 0.f})));
  out.sum().backward();
  CHECK(torch::isfinite(q.grad()).all().item<bool>());
}

TEST_CASE("attention: every key allowed needs no mask", "[unit][attention]") {
  CHECK_FALSE(attention_mask(torch::ones({2, 3, 4}, torch::kBool)).bias.defined());
}

TEST_CASE("attention: the causal mask lets query i see keys 0..i", "[unit][attention]") {
  // Equal scores: query i averages values 0..i.
  const at::Tensor v = rows({{3}, {5}, {10}});
  const at::Tensor zeros = torch::zeros({1, 1, 3, 1});
  const at::Tensor out = scaled_dot_product_attention(zeros, zeros, v, causal_attention_mask(3));
  CHECK(torch::allclose(out.flatten(), torch::tensor({3.f, 4.f, 6.f}), 1e-6, 1e-6));
}

TEST_CASE("attention: without gradients the query blocks give the unblocked result", "[unit][attention]") {
  torch::manual_seed(3);
  // 2100 queries over 8192 keys: 17.2 M scores, over the 16 M block, so two blocks.
  const at::Tensor q = torch::randn({1, 1, 2100, 4}), k = torch::randn({1, 1, 8192, 4});
  const at::Tensor v = torch::randn({1, 1, 8192, 3});
  const at::Tensor allowed = torch::rand({1, 2100, 8192}) > 0.3;
  const AttentionMask mask = attention_mask(allowed);
  const at::Tensor whole = scaled_dot_product_attention(q, k, v, mask);  // gradients on: one block
  torch::NoGradGuard no_grad;
  const at::Tensor blocked = scaled_dot_product_attention(q, k, v, mask);
  CHECK(torch::allclose(blocked, whole, 1e-6, 1e-6));
}

TEST_CASE("attention within a video: pixels of a frame, or a pixel's frames causally", "[unit][attention]") {
  torch::manual_seed(4);
  const at::Tensor v = torch::randn({2, 3, 2, 2, 5});  // [B, T, H, W, C]
  const at::Tensor zero = torch::zeros_like(v);        // equal scores: plain averages
  const at::Tensor spatial = attend_within_video(zero, zero, v, false);
  CHECK(torch::allclose(spatial, v.mean({2, 3}, true).expand_as(v), 1e-6, 1e-6));
  const at::Tensor temporal = attend_within_video(zero, zero, v, true);
  const at::Tensor running = v.cumsum(1) / torch::arange(1, 4, torch::kFloat).view({1, 3, 1, 1, 1});
  CHECK(torch::allclose(temporal, running, 1e-6, 1e-6));
}

TEST_CASE("transformer blocks: options in LibTorch's style, clone() copies the weights", "[unit][attention]") {
  torch::manual_seed(5);
  EncoderBlock block(BlockOptions(8, 2).mlp("gelu").bias(true).norm_bias(true));
  CHECK(block->options.mlp() == "gelu");
  auto named = block->named_parameters();
  CHECK(named.contains("attn.qkv.bias"));
  CHECK(named.contains("mlp.fc1.weight"));
  CHECK(named.contains("norm1.bias"));
  const auto copy = std::dynamic_pointer_cast<EncoderBlockImpl>(block->clone());
  REQUIRE(copy);
  const at::Tensor x = torch::randn({1, 3, 8});
  CHECK(torch::equal(copy->forward(x, {}), block->forward(x, {})));
  copy->named_parameters()["attn.qkv.weight"].data().add_(1);  // a deep copy: the original is untouched
  CHECK_FALSE(torch::equal(copy->forward(x, {}), block->forward(x, {})));
  CHECK_THROWS_WITH(Attention(AttentionOptions(10, 4)), Catch::Contains("not a multiple of heads 4"));
}

TEST_CASE("attention within a video: scaling before the fp32 cast is the video tokenizer's formula",
          "[unit][attention]") {
  torch::manual_seed(6);
  for (const bool temporal : {false, true}) {
    for (const bool bf16 : {false, true}) {
      const at::Tensor qkv = torch::randn({2, 5, 4, 4, 3 * 16});  // [B, T, H, W, 3C]
      const int64_t s = temporal ? 2 * 4 * 4 : 2 * 5, n = temporal ? 5 : 16;
      // Written out: sequences of the fused projection, scores / sqrt(C) in the matmul's dtype.
      at::Tensor seq = temporal ? qkv.permute({0, 2, 3, 1, 4}).reshape({s, n, 48}) : qkv.view({s, n, 48});
      if (bf16) seq = seq.to(at::kBFloat16);
      const auto p = seq.chunk(3, -1);
      at::Tensor scores = p[0].matmul(p[1].transpose(1, 2)) / std::sqrt(16.0);
      if (temporal) scores = scores.masked_fill(torch::ones({n, n}, torch::kBool).triu(1), -INFINITY);
      at::Tensor expected = torch::softmax(scores, -1, at::kFloat).to(p[2].scalar_type()).matmul(p[2]).to(at::kFloat);
      expected = temporal ? expected.view({2, 4, 4, 5, 16}).permute({0, 3, 1, 2, 4}) : expected.view({2, 5, 4, 4, 16});
      const auto parts = (bf16 ? qkv.to(at::kBFloat16) : qkv).chunk(3, -1);
      const at::Tensor out =
          attend_within_video(parts[0], parts[1], parts[2], temporal, ScoreScaling::kBeforeFp32Cast).to(at::kFloat);
      CHECK(torch::allclose(out, expected, bf16 ? 1e-2 : 1e-6, bf16 ? 1e-2 : 1e-6));
      CHECK(torch::equal(out, expected));  // bit for bit: what trained checkpoints saw
    }
  }
}
