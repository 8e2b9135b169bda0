// Any-to-any decoding (design.md §10): schedules, ROAR coverage, CFG, top-p / top-k, the
// unconditional pass, determinism.
#include "models/egom2p_generator.h"
#include "models/sincos_posemb.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>
#include <catch2/catch.hpp>

#include <numeric>
#include <set>

using namespace egom2p;
using namespace egom2p::models;

namespace {
EgoM2P one_layer_model() {
  torch::manual_seed(4);
  EgoM2PConfig c;
  c.dim = 24;
  c.encoder_layers = c.decoder_layers = 1;
  c.heads = 2;
  return EgoM2P(c, std::vector<ModalitySpec>{{"vid", 11, sincos_3d(2, 2, 2, 24)}, {"seq", 7, sincos_1d(5, 24)}});
}
std::vector<ClipTokens> conditions() {
  return {{at::arange(8, at::kLong) % 11, at::Tensor()}, {(at::arange(8, at::kLong) * 3) % 11, at::Tensor()}};
}
}  // namespace

TEST_CASE("generator: decoding schedules sum to n, one step decodes everything", "[unit][generator]") {
  CHECK(decoding_schedule(30, 1, "linear") == std::vector<int64_t>{30});
  CHECK(decoding_schedule(10, 3, "linear") == std::vector<int64_t>{3, 3, 4});  // diff(floor(linspace(0, 10, 4)))
  const auto cos = decoding_schedule(320, 4, "cosine");
  CHECK(std::accumulate(cos.begin(), cos.end(), int64_t{0}) == 320);
  CHECK(cos.front() < cos.back());  // few tokens first
  for (int64_t v : decoding_schedule(5, 5, "cosine")) CHECK(v == 1);
  CHECK_THROWS_AS(decoding_schedule(5, 6, "linear"), UsageError);
  CHECK_THROWS_AS(decoding_schedule(5, 2, "square"), UsageError);
}

TEST_CASE("generator: CFG, top-p and top-k on fixed logits", "[unit][generator]") {
  const at::Tensor lc = at::tensor({1.0f, 2.0f, 0.5f}), lu = at::tensor({0.5f, 1.0f, 1.5f});
  CHECK(at::allclose(guided_logits(lc, lu, 2.0), at::tensor({1.5f, 3.0f, -0.5f})));  // l_u + w (l_c - l_u)
  CHECK(at::allclose(guided_logits(lc, lu, 1.0), lc));
  // Probabilities 0.5, 0.3, 0.15, 0.05 (in a shuffled order): p = 0.7 keeps {0.5, 0.3} (0.5 alone
  // is below 0.7, 0.8 crosses it); p = 0.8 likewise; p = 0.81 adds 0.15; p = 0.4 keeps only 0.5.
  const at::Tensor l = at::log(at::tensor({0.15f, 0.5f, 0.05f, 0.3f})).unsqueeze(0);
  auto kept = [&](double p) {
    std::set<int64_t> k;
    const at::Tensor f = top_p_filter(l, p)[0];
    for (int64_t i = 0; i < 4; ++i)
      if (std::isfinite(f[i].item<float>())) k.insert(i);
    return k;
  };
  CHECK(kept(0.7) == std::set<int64_t>{1, 3});
  CHECK(kept(0.81) == std::set<int64_t>{0, 1, 3});
  CHECK(kept(0.4) == std::set<int64_t>{1});
  CHECK(kept(1.0) == std::set<int64_t>{0, 1, 2, 3});
  const at::Tensor k2 = top_k_filter(l, 2)[0];
  CHECK(std::isfinite(k2[1].item<float>()));
  CHECK(std::isfinite(k2[3].item<float>()));
  CHECK_FALSE(std::isfinite(k2[0].item<float>()));
  at::Generator gen = at::detail::createCPUGenerator(1);
  CHECK(sample_codes(l, 0.0, gen).item<int64_t>() == 1);
}

TEST_CASE("generator: every position decoded once, the unconditional pass sees no condition", "[unit][generator]") {
  Generator g(one_layer_model());
  const auto cond = conditions();
  // The step batches as generate() builds them.
  const at::Tensor tokens = at::zeros({2, 5}, at::kLong);
  const std::vector<std::vector<int64_t>> decoded{{0, 3}, {1}}, chosen{{2, 4}, {0, 2}};
  const TokenBatch c = g.step_batch(cond, 1, tokens, decoded, chosen, false);
  const TokenBatch u = g.step_batch(cond, 1, tokens, decoded, chosen, true);
  CHECK((c.input_modality.eq(0) & c.input_mask).sum().item<int64_t>() == 16);  // all 8 "vid" tokens of both clips
  CHECK((u.input_modality.eq(0) & u.input_mask).sum().item<int64_t>() == 0);   // none unconditioned
  CHECK((u.input_modality.eq(1) & u.input_mask).sum().item<int64_t>() == 3);   // the decoded "seq" tokens
  CHECK(c.target_mask.sum().item<int64_t>() == 4);

  GenerationOptions o;
  o.steps = 5;  // one token per step
  o.temperature = 1.0;
  o.top_p = 1.0;
  const at::Tensor a = g.generate(cond, 1, o);
  REQUIRE(a.sizes() == at::IntArrayRef({2, 5}));
  CHECK(((a >= 0) & (a < 7)).all().item<bool>());
  REQUIRE(g.last_steps().size() == 5);
  for (int64_t clip = 0; clip < 2; ++clip) {
    std::multiset<int64_t> seen;
    for (const auto& step : g.last_steps()) {
      CHECK(step[clip].size() == 1);
      seen.insert(step[clip].begin(), step[clip].end());
    }
    CHECK(seen == std::multiset<int64_t>{0, 1, 2, 3, 4});  // each position exactly once
  }
  CHECK(at::equal(a, g.generate(cond, 1, o)));  // same seed, same output
  o.seed = 77;
  bool differs = false;
  for (int i = 0; i < 5 && !differs; ++i, ++o.seed) differs = !at::equal(a, g.generate(cond, 1, o));
  CHECK(differs);  // at temperature 1 another seed draws other codes
  o.steps = 1;
  o.cfg = 1.0;
  CHECK(g.generate(cond, 1, o).sizes() == at::IntArrayRef({2, 5}));
  CHECK(g.last_steps().size() == 1);  // s = 1: all targets in one step
  CHECK(g.last_steps()[0][0].size() == 5);
}

TEST_CASE(
    "generator: the target cross-entropy is the teacher-forced CE of every position, unconditioned it "
    "ignores the conditions",
    "[unit][generator]") {
  EgoM2P model = one_layer_model();
  Generator g(model);
  const auto cond = conditions();
  const at::Tensor truth = at::tensor({0, 3, 6, 2, 5, 1, 1, 4, 0, 6}, at::kLong).view({2, 5});
  // By hand: one forward of the batch with every "seq" position a target, -mean log p(truth).
  std::vector<int64_t> all{0, 1, 2, 3, 4};
  const TokenBatch b = g.step_batch(cond, 1, truth, {{}, {}}, {all, all}, false);
  torch::NoGradGuard no_grad;
  model->eval();
  const at::Tensor logits = model->forward(b).logits[1].to(at::kDouble);  // [10, 7], batch-major
  const double by_hand = -at::log_softmax(logits, 1).gather(1, truth.view({10, 1})).mean().item<double>();
  CHECK(g.target_cross_entropy(cond, 1, truth, false) == Approx(by_hand).epsilon(1e-5));

  auto other = cond;
  other[0][0] = (other[0][0] + 5) % 11;
  // Unconditioned, the batch is the same whatever the conditions: the same number exactly. A
  // random small model reacts to its conditions only slightly (here ~1e-5 nats), but it does.
  CHECK(g.target_cross_entropy(other, 1, truth, true) == g.target_cross_entropy(cond, 1, truth, true));
  CHECK(std::abs(g.target_cross_entropy(other, 1, truth, false) - g.target_cross_entropy(cond, 1, truth, false)) >
        1e-8);
  CHECK_THROWS(g.target_cross_entropy(cond, 1, truth.view({1, 10}), false));
}

TEST_CASE("generator: samples are independent decodes of each clip, one of them equals generate()",
          "[unit][generator]") {
  Generator g(one_layer_model());
  const auto cond = conditions();
  GenerationOptions o;
  o.steps = 2;
  o.temperature = 1.0;
  o.top_p = 1.0;
  o.seed = 3;
  const at::Tensor one = g.generate_samples(cond, 1, o, 1);
  REQUIRE(one.sizes() == at::IntArrayRef({1, 2, 5}));
  CHECK(at::equal(one[0], g.generate(cond, 1, o)));
  const at::Tensor many = g.generate_samples(cond, 1, o, 6);
  REQUIRE(many.sizes() == at::IntArrayRef({6, 2, 5}));
  CHECK(at::equal(many, g.generate_samples(cond, 1, o, 6)));  // seeded
  // At temperature 1 over 7 codes, six draws of 5 tokens are not all the same sequence.
  bool differ = false;
  for (int64_t s = 1; s < 6; ++s) differ = differ || !at::equal(many[s][0], many[0][0]);
  CHECK(differ);
  // Each draw is a real decode of its clip: every code is in range.
  CHECK(((many >= 0) & (many < 7)).all().item<bool>());
  CHECK_THROWS_AS(g.generate_samples(cond, 1, o, 0), UsageError);
  // One step shares a forward pass between a clip's draws: at temperature 0 every draw is the
  // argmax, which is generate()'s; at temperature 1 they are draws (not copies), and seeded.
  o.steps = 1;
  o.temperature = 0.0;
  const at::Tensor argmax = g.generate_samples(cond, 1, o, 4);
  for (int64_t s = 0; s < 4; ++s) CHECK(at::equal(argmax[s], g.generate(cond, 1, o)));
  o.temperature = 1.0;
  const at::Tensor one_step = g.generate_samples(cond, 1, o, 8);
  CHECK(at::equal(one_step, g.generate_samples(cond, 1, o, 8)));
  bool spread = false;
  for (int64_t s = 1; s < 8; ++s) spread = spread || !at::equal(one_step[s][1], one_step[0][1]);
  CHECK(spread);
}

TEST_CASE("generator: chained generation decodes each step in order, each joining the next's conditions",
          "[unit][generator]") {
  torch::manual_seed(5);
  EgoM2PConfig c;
  c.dim = 24;
  c.encoder_layers = c.decoder_layers = 1;
  c.heads = 2;
  Generator g(
      EgoM2P(c, std::vector<ModalitySpec>{
                    {"vid", 11, sincos_3d(2, 2, 2, 24)}, {"a", 7, sincos_1d(5, 24)}, {"b", 9, sincos_1d(4, 24)}}));
  std::vector<ClipTokens> cond{{at::arange(8, at::kLong) % 11, at::Tensor(), at::Tensor()},
                               {(at::arange(8, at::kLong) * 3) % 11, at::Tensor(), at::Tensor()}};
  GenerationOptions o;
  o.steps = 2;
  o.temperature = 1.0;
  o.top_p = 1.0;
  ChainStep via{1, o};
  via.options.seed = 11;
  // By hand: decode "a", put it beside the conditions, decode "b".
  const at::Tensor a = g.generate(cond, 1, via.options);
  auto with_a = cond;
  for (size_t k = 0; k < 2; ++k) with_a[k][1] = a[static_cast<int64_t>(k)];
  const at::Tensor by_hand = g.generate(with_a, 2, o);
  const at::Tensor chained = g.generate_via(cond, {via}, 2, o);
  REQUIRE(chained.sizes() == at::IntArrayRef({2, 4}));
  CHECK(at::equal(chained, by_hand));
  // The last step saw "a": its first batch holds a's 5 tokens per clip as inputs.
  const TokenBatch first = g.step_batch(with_a, 2, at::zeros({2, 4}, at::kLong), {{}, {}}, {{0}, {0}}, false);
  CHECK((first.input_modality.eq(1) & first.input_mask).sum().item<int64_t>() == 10);
  CHECK(at::equal(g.generate_samples(cond, 2, o, 1, {via})[0], by_hand));
  CHECK_THROWS_AS(g.generate_via(cond, {ChainStep{2, o}}, 2, o), UsageError);

  // Draws that share the way: one decode of "a" per clip serves all 6 draws of "b" ...
  const at::Tensor shared = g.generate_samples(cond, 2, o, 6, {via}, 1);
  REQUIRE(shared.sizes() == at::IntArrayRef({6, 2, 4}));
  CHECK(at::equal(shared, g.generate_samples(with_a, 2, o, 6)));
  // ... two decodes of "a" per clip serve 3 draws each: draw s saw way s % 2.
  const at::Tensor ways = g.generate_samples(cond, 1, via.options, 2);  // [2, clips, 5]
  std::vector<ClipTokens> with_ways;
  for (int64_t v = 0; v < 2; ++v)
    for (size_t k = 0; k < 2; ++k) {
      with_ways.push_back(cond[k]);
      with_ways.back()[1] = ways[v][static_cast<int64_t>(k)];
    }
  const at::Tensor by_way = g.generate_samples(with_ways, 2, o, 3);  // [3, 2 ways * 2 clips, 4]
  CHECK(at::equal(g.generate_samples(cond, 2, o, 6, {via}, 2), by_way.view({6, 2, 4})));
  // ... and by default each draw has its own way, as via_samples = samples.
  CHECK(at::equal(g.generate_samples(cond, 2, o, 6, {via}), g.generate_samples(cond, 2, o, 6, {via}, 6)));
  CHECK_THROWS_AS(g.generate_samples(cond, 2, o, 6, {via}, 4), UsageError);
}
