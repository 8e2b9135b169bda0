// The EgoM2P encoder-decoder (design.md §8): attention structure, padding, the loss, parameter counts
// and weight-decay groups.
#include "models/egom2p_model.h"
#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"
#include "framework/io/module_io.h"
#include "framework/runtime/error.h"
#include "framework/tokens/sample_stream.h"
#include "framework/training/trainer.h"
#include "models/sincos_posemb.h"

#include <fmt/format.h>
#include <torch/torch.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

using namespace egom2p;
using namespace egom2p::models;

namespace {

EgoM2PConfig small_config() {
  EgoM2PConfig c;
  c.dim = 24;
  c.encoder_layers = 2;
  c.decoder_layers = 2;
  c.heads = 2;
  return c;
}

// "vid": 2x2x2 grid of 11 codes, "seq": 5 tokens of 7 codes.
EgoM2P small_model(EgoM2PConfig c = small_config()) {
  torch::manual_seed(3);
  return EgoM2P(c, std::vector<ModalitySpec>{{"vid", 11, sincos_3d(2, 2, 2, c.dim)}, {"seq", 7, sincos_1d(5, c.dim)}});
}

TokenSample sample(std::vector<int64_t> vid_in, std::vector<int64_t> vid_tgt, std::vector<int64_t> seq_in,
                   std::vector<int64_t> seq_tgt, int64_t offset = 0) {
  TokenSample s;
  s.tokens = {(at::arange(8, at::kLong) * 3 + offset) % 11, (at::arange(5, at::kLong) * 2 + offset) % 7};
  s.selection = {{vid_in, vid_tgt}, {seq_in, seq_tgt}};
  return s;
}

// Two samples; the second has fewer tokens, so both budgets carry padding.
TokenBatch batch() {
  return collate({sample({0, 3, 5}, {1, 2, 7}, {0, 4}, {1, 3}), sample({2}, {4, 6}, {1}, {0}, 1)}, 6, 6, 2);
}

bool same(const at::Tensor& a, const at::Tensor& b, double tol = 1e-6) {
  return a.sizes() == b.sizes() && at::allclose(a, b, 0, tol);
}

}  // namespace

TEST_CASE("EgoM2P: a modality's predictions ignore the other modality's targets", "[unit][egom2p]") {
  EgoM2P model = small_model();
  model->eval();
  torch::NoGradGuard no_grad;
  const TokenBatch a = batch();
  TokenBatch b = a;
  b.target_tokens = a.target_tokens.clone();
  b.target_position = a.target_position.clone();
  // Other values and other positions for every "seq" target.
  const at::Tensor seq = a.target_modality.eq(1) & a.target_mask;
  b.target_tokens.masked_fill_(seq, 6);
  b.target_position.masked_fill_(seq, 4);
  const auto oa = model->forward(a), ob = model->forward(b);
  CHECK(same(oa.logits[0], ob.logits[0]));              // "vid" unchanged
  CHECK_FALSE(same(oa.logits[1], ob.logits[1], 1e-4));  // "seq" did change (the check can fail)
  // The input side does reach the decoder: another visible token changes "vid" predictions.
  TokenBatch c = a;
  c.input_tokens = a.input_tokens.clone();
  c.input_tokens[0][0] = 10;
  CHECK_FALSE(same(oa.logits[0], model->forward(c).logits[0], 1e-5));
}

TEST_CASE("EgoM2P: padded positions influence neither outputs nor gradients", "[unit][egom2p]") {
  EgoM2P model = small_model();
  const TokenBatch a = batch();
  TokenBatch b = a;
  for (auto [tokens, modality, position, mask] :
       {std::tuple{&b.input_tokens, &b.input_modality, &b.input_position, &a.input_mask},
        std::tuple{&b.target_tokens, &b.target_modality, &b.target_position, &a.target_mask}}) {
    const at::Tensor pad = mask->logical_not();
    REQUIRE(pad.any().item<bool>());
    *tokens = tokens->masked_fill(pad, 5);
    *modality = modality->masked_fill(pad, 0);  // even a real modality id, as long as the mask says padding
    *position = position->masked_fill(pad, 3);
  }
  auto grads = [&](const TokenBatch& x) {
    model->zero_grad();
    const auto out = model->forward(x);
    out.loss.backward();
    std::vector<at::Tensor> g;
    for (const auto& p : model->parameters()) g.push_back(p.grad().defined() ? p.grad().clone() : at::zeros_like(p));
    return std::pair{out, g};
  };
  const auto [oa, ga] = grads(a);
  const auto [ob, gb] = grads(b);
  CHECK(oa.loss.item<double>() == Approx(ob.loss.item<double>()).epsilon(1e-7));
  for (size_t m = 0; m < 2; ++m) CHECK(same(oa.logits[m], ob.logits[m]));
  REQUIRE(ga.size() == gb.size());
  for (size_t i = 0; i < ga.size(); ++i) {
    CHECK(at::isfinite(ga[i]).all().item<bool>());  // padding rows attend to nothing, without NaN
    CHECK(same(ga[i], gb[i]));
  }
}

TEST_CASE("EgoM2P: the loss is the mean over modalities of each one's mean cross-entropy", "[unit][egom2p]") {
  EgoM2P model = small_model();
  torch::NoGradGuard no_grad;
  const TokenBatch x = batch();
  const auto out = model->forward(x);
  // By hand: -log softmax(logits)[target], averaged per modality over its targets in batch order.
  double total = 0;
  for (int64_t m = 0; m < 2; ++m) {
    std::vector<int64_t> targets;
    for (int64_t b = 0; b < 2; ++b)
      for (int64_t j = 0; j < 6; ++j)
        if (x.target_mask[b][j].item<bool>() && x.target_modality[b][j].item<int64_t>() == m)
          targets.push_back(x.target_tokens[b][j].item<int64_t>());
    const at::Tensor logits = out.logits[m].to(at::kDouble);
    REQUIRE(logits.size(0) == static_cast<int64_t>(targets.size()));
    double ce = 0;
    for (size_t i = 0; i < targets.size(); ++i) {
      double z = 0;
      for (int64_t v = 0; v < logits.size(1); ++v) z += std::exp(logits[i][v].item<double>());
      ce += std::log(z) - logits[i][targets[i]].item<double>();
    }
    ce /= static_cast<double>(targets.size());
    CHECK(out.modality_ce.at(m).item<double>() == Approx(ce).epsilon(1e-5));
    total += ce / 2;
  }
  CHECK(out.loss.item<double>() == Approx(total).epsilon(1e-5));
}

TEST_CASE("EgoM2P: model.dropout acts in training only, and 0 leaves the model as it was", "[unit][egom2p]") {
  torch::NoGradGuard no_grad;
  const TokenBatch x = batch();
  EgoM2PConfig c = small_config();
  c.dropout = 0.5;
  EgoM2P dropped = small_model(c), plain = small_model();  // the same seed: the same weights
  // Training: two forwards draw different masks, and differ from the model without dropout.
  dropped->train();
  plain->train();
  const at::Tensor a = dropped->forward(x).logits[0], b = dropped->forward(x).logits[0];
  const at::Tensor p = plain->forward(x).logits[0];
  CHECK_FALSE(same(a, b, 1e-4));
  CHECK_FALSE(same(a, p, 1e-4));
  CHECK(same(p, plain->forward(x).logits[0]));  // no dropout: training forwards repeat
  // Evaluation: no dropout, the same outputs as the model without it.
  dropped->eval();
  plain->eval();
  for (size_t m = 0; m < 2; ++m) CHECK(same(dropped->forward(x).logits[m], plain->forward(x).logits[m]));
  EgoM2PConfig bad;
  try {
    ConfigReader::read(parse_config_text("dropout: 1\n", "m.yaml"), bad);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("m.yaml:1:10: dropout"));
  }
}

TEST_CASE("EgoM2P: model.loss_weights weight each modality's mean cross-entropy in the loss", "[unit][egom2p]") {
  torch::NoGradGuard no_grad;
  const TokenBatch x = batch();
  const auto plain = small_model()->forward(x);
  const double vid = plain.modality_ce.at(0).item<double>(), seq = plain.modality_ce.at(1).item<double>();
  EgoM2PConfig c = small_config();
  c.loss_weights = {"seq=3"};
  const auto weighted = small_model(c)->forward(x);  // the same weights (same seed): only the mean differs
  CHECK(weighted.modality_ce.at(1).item<double>() == Approx(seq).epsilon(1e-6));
  CHECK(weighted.loss.item<double>() == Approx((vid + 3 * seq) / 4).epsilon(1e-5));
  c.loss_weights = {"vid=0"};  // a weight of 0 leaves the modality out of the loss (still reported)
  CHECK(small_model(c)->forward(x).loss.item<double>() == Approx(seq).epsilon(1e-5));
  c.loss_weights = {"vid=2", "seq=2"};  // equal weights: the plain mean
  CHECK(small_model(c)->forward(x).loss.item<double>() == Approx(plain.loss.item<double>()).epsilon(1e-6));
  c.loss_weights = {"gaze=2"};
  CHECK_THROWS_WITH(small_model(c), Catch::Contains("'gaze=2' names no modality of the model (vid, seq)"));
  std::string name;
  double w = 0;
  CHECK(parse_loss_weight("gaze=0.5", name, w));
  CHECK((name == "gaze" && w == 0.5));
  for (const char* bad : {"gaze", "=2", "gaze=", "gaze=-1", "gaze=2x", "gaze=nan"})
    CHECK_FALSE(parse_loss_weight(bad, name, w));
}

TEST_CASE("EgoM2P: smoothed code targets spread over the nearest codes by the median spacing", "[unit][egom2p]") {
  // Five codes on a line at 0, 1, 2, 3 and 10: the median nearest-code distance is 1.
  const at::Tensor v = at::tensor({0.0, 1.0, 2.0, 3.0, 10.0}, at::kDouble).unsqueeze(1);
  const at::Tensor q = smoothed_code_targets(v, 1.0).to(at::kDouble);
  REQUIRE(q.sizes() == at::IntArrayRef({5, 5}));
  CHECK(same(q.sum(1), at::ones({5}, at::kDouble), 1e-6));
  // Row 1: weights exp(-d^2 / 2) at distances 1, 0, 1, 2, 9.
  const double z = 1 + 2 * std::exp(-0.5) + std::exp(-2.0) + std::exp(-40.5);
  CHECK(q[1][1].item<double>() == Approx(1 / z).epsilon(1e-5));
  CHECK(q[1][0].item<double>() == Approx(std::exp(-0.5) / z).epsilon(1e-5));
  CHECK(q[1][3].item<double>() == Approx(std::exp(-2.0) / z).epsilon(1e-5));
  CHECK(q[4][4].item<double>() > 0.999);  // a code far from the others keeps its own target
  // The width scales with the spacing, whatever the units: the same codes x 100 give the same rows.
  CHECK(same(smoothed_code_targets(v * 100, 1.0).to(at::kDouble), q, 1e-5));
  // Narrow: nearly the true code alone. A duplicate pair does not make the scale 0.
  CHECK(smoothed_code_targets(v, 0.1)[1][1].item<double>() > 0.999);
  const at::Tensor dup = at::tensor({0.0, 0.0, 1.0, 2.0}, at::kDouble).unsqueeze(1);
  CHECK(smoothed_code_targets(dup, 1.0)[0][0].item<double>() ==
        Approx(smoothed_code_targets(dup, 1.0)[0][1].item<double>()));
  CHECK(smoothed_code_targets(dup, 1.0).isfinite().all().item<bool>());
  CHECK_THROWS_WITH(smoothed_code_targets(at::zeros({3, 2}), 1.0), Catch::Contains("all 3 code vectors are equal"));
  CHECK_THROWS_WITH(smoothed_code_targets(at::zeros({1, 2}), 1.0), Catch::Contains("expected [V >= 2, d]"));
}

TEST_CASE("EgoM2P: model.code_smoothing trains a modality on the smoothed targets, and logs the plain CE",
          "[unit][egom2p]") {
  torch::NoGradGuard no_grad;
  const TokenBatch x = batch();
  const at::Tensor vectors = at::arange(7, at::kFloat).unsqueeze(1);  // "seq" codes on a line
  const auto specs = [&](const EgoM2PConfig& c) {
    return std::vector<ModalitySpec>{{"vid", 11, sincos_3d(2, 2, 2, c.dim), {}},
                                     {"seq", 7, sincos_1d(5, c.dim), vectors}};
  };
  EgoM2PConfig c = small_config();
  torch::manual_seed(3);
  const auto plain = EgoM2P(c, specs(c))->forward(x);
  c.code_smoothing = {"seq=1.5"};
  torch::manual_seed(3);
  const auto smoothed = EgoM2P(c, specs(c))->forward(x);  // the same weights: only the loss differs
  for (size_t m : {0, 1})                                 // vid, seq
    CHECK(smoothed.modality_ce.at(m).item<double>() == Approx(plain.modality_ce.at(m).item<double>()).epsilon(1e-6));
  // By hand: seq's term is -sum_c q[t, c] log p(c), averaged over its targets.
  const at::Tensor q = smoothed_code_targets(vectors, 1.5);
  std::vector<int64_t> targets;
  for (int64_t b = 0; b < 2; ++b)
    for (int64_t j = 0; j < 6; ++j)
      if (x.target_mask[b][j].item<bool>() && x.target_modality[b][j].item<int64_t>() == 1)
        targets.push_back(x.target_tokens[b][j].item<int64_t>());
  const at::Tensor log_p = at::log_softmax(smoothed.logits[1].to(at::kFloat), 1);
  double soft = 0;
  for (size_t i = 0; i < targets.size(); ++i)
    soft -= (q[targets[i]] * log_p[static_cast<int64_t>(i)]).sum().item<double>();
  soft /= static_cast<double>(targets.size());
  CHECK(std::abs(soft - plain.modality_ce.at(1).item<double>()) > 0.01);  // another loss than the plain CE
  CHECK(smoothed.loss.item<double>() == Approx((plain.modality_ce.at(0).item<double>() + soft) / 2).epsilon(1e-5));
  // Bad entries name the key: an unknown modality, one without code vectors, a width of 0.
  // Only the modality it names has its code vectors loaded for it (app::build_model asks this).
  CHECK(c.reads_code_vectors("seq"));
  CHECK_FALSE(c.reads_code_vectors("vid"));
  c.code_embeddings = true;
  CHECK(c.reads_code_vectors("vid"));
  c.code_embeddings = false;
  c.code_smoothing = {"gaze=1"};
  CHECK_THROWS_WITH(EgoM2P(c, specs(c)),
                    Catch::Contains("model.code_smoothing: 'gaze=1' names no modality of the model (vid, seq)"));
  c.code_smoothing = {"vid=1"};
  CHECK_THROWS_WITH(EgoM2P(c, specs(c)), Catch::Contains("the tokenizer of vid gives no code vectors"));
  c.code_smoothing = {"seq=1"};  // a table of the wrong size
  CHECK_THROWS_WITH(EgoM2P(c, std::vector<ModalitySpec>{{"seq", 7, sincos_1d(5, c.dim), torch::randn({6, 1})}}),
                    Catch::Contains("seq code vectors are [6, 1], expected [7, d]"));
  EgoM2PConfig bad;
  try {
    ConfigReader::read(parse_config_text("code_smoothing: [seq=0]\n", "m.yaml"), bad);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("m.yaml:1") && Catch::Contains("'seq=0': expected modality=s with s > 0"));
  }
}

TEST_CASE("EgoM2P: parameter counts follow the formula, heads tied or not", "[unit][egom2p]") {
  EgoM2PConfig c = small_config();
  EgoM2P tied = small_model(c);
  CHECK(count_parameters(*tied) == egom2p_parameter_formula(c, {11, 7}));
  c.tie_heads = false;
  EgoM2P untied = small_model(c);
  CHECK(count_parameters(*untied) == egom2p_parameter_formula(c, {11, 7}));
  CHECK(count_parameters(*untied) - count_parameters(*tied) == (11 + 7) * 24);
  c.mlp = "gelu";
  c.bias = true;
  CHECK(count_parameters(*small_model(c)) == egom2p_parameter_formula(c, {11, 7}));

  // The base model (design.md §8), counted by hand: D 768, SwiGLU hidden int(2 * 4 * 768 / 3) = 2048.
  const int64_t d = 768, h = 2048;
  const int64_t enc = 2 * d + 4 * d * d + 3 * d * h, dec = 4 * d + 8 * d * d + 3 * d * h;
  const int64_t emb = (64000 + 64000 + 256 + 256) * d + 4 * d;
  const int64_t base_tied = 12 * enc + 12 * dec + emb + d + 2 * d + d * d;
  EgoM2PConfig base;
  base.dim = 768;
  base.encoder_layers = base.decoder_layers = base.heads = 12;
  CHECK(egom2p_parameter_formula(base, {64000, 64000, 256, 256}) == base_tied);
  CHECK(base_tied == Approx(298e6).epsilon(0.01));  // design.md §8: ~298M tied, ~400M untied
  base.tie_heads = false;
  CHECK(egom2p_parameter_formula(base, {64000, 64000, 256, 256}) == base_tied + (64000 + 64000 + 256 + 256) * d);
  // And the module really has that many (built once: ~1.2 GB of fp32).
  base.tie_heads = true;
  EgoM2P big(base, std::vector<ModalitySpec>{{"rgb", 64000, sincos_3d(5, 32, 32, d)},
                                             {"depth", 64000, sincos_3d(5, 32, 32, d)},
                                             {"gaze", 256, sincos_1d(30, d)},
                                             {"cam", 256, sincos_1d(30, d)}});
  CHECK(count_parameters(*big) == base_tied);
}

TEST_CASE("EgoM2P: weight decay skips modality embeddings, mask token, norms, decays token embeddings",
          "[unit][egom2p]") {
  EgoM2P model = small_model();
  const auto groups = parameter_groups(*model, 0.05);
  std::set<const void*> no_decay;
  for (const auto& g : groups)
    if (static_cast<const torch::optim::AdamWOptions&>(g.options()).weight_decay() == 0.0)
      for (const auto& p : g.params()) no_decay.insert(p.unsafeGetTensorImpl());
  for (const auto& p : model->named_parameters()) {
    const std::string& n = p.key();
    const bool exempt = no_decay.count(p.value().unsafeGetTensorImpl()) > 0;
    INFO(n);
    if (n.find("modality_embedding") != std::string::npos || n == "mask_token" || n.find("norm") != std::string::npos)
      CHECK(exempt);
    else
      CHECK_FALSE(exempt);  // token embeddings (tied heads), attention and MLP weights
  }
}

TEST_CASE("EgoM2P: code embeddings start from the tokenizer's code vectors, tied heads or not", "[unit][egom2p]") {
  // "seq" codes 0 and 1 share a vector, code 2 is far from both: with code_embeddings their
  // embeddings (and, with tied heads, their logits) start equal; the learned table starts at 0.
  at::Tensor vectors = torch::randn({7, 3});
  vectors[1] = vectors[0];
  for (const bool tie : {true, false}) {
    INFO("tie_heads " << tie);
    EgoM2PConfig c = small_config();
    c.code_embeddings = true;
    c.tie_heads = tie;
    c.token_embedding_std = 1.0;  // as the tiny config: at 0.02 the codes barely move the logits
    torch::manual_seed(5);
    EgoM2P model(c, std::vector<ModalitySpec>{{"vid", 11, sincos_3d(2, 2, 2, c.dim), {}},
                                              {"seq", 7, sincos_1d(5, c.dim), vectors}});
    // Only "seq" has vectors: one projection in (tied) or in and out (untied).
    CHECK(count_parameters(*model) == egom2p_parameter_formula(c, {11, 7}, {0, 3}));
    CHECK(count_parameters(*model) ==
          egom2p_parameter_formula(small_config(), {11, 7}) + (tie ? 0 : (11 + 7) * 24) + 3 * 24 * (tie ? 1 : 2));
    model->eval();
    torch::NoGradGuard no_grad;
    TokenSample a = sample({0, 1}, {2, 3}, {0}, {1, 2});
    TokenSample b = a;
    a.tokens[1] = at::tensor({0, 0, 0, 0, 0}, at::kLong);
    b.tokens[1] = at::tensor({1, 1, 1, 1, 1}, at::kLong);  // code 1: the same vector as 0
    TokenSample far = a;
    far.tokens[1] = at::tensor({2, 2, 2, 2, 2}, at::kLong);
    auto seq_logits = [&](const TokenSample& s) { return model->forward(collate({s}, 3, 4, 2)).logits[1]; };
    CHECK(same(seq_logits(a), seq_logits(b)));
    CHECK_FALSE(same(seq_logits(a), seq_logits(far), 1e-3));
    if (tie) {  // the logits of codes 0 and 1 are the same too: their rows of the table are
      const at::Tensor l = seq_logits(a);
      CHECK(same(l.select(1, 0), l.select(1, 1)));
    }
  }
  // Without code_embeddings the vectors are ignored, and so is their count.
  EgoM2PConfig plain = small_config();
  EgoM2P ignored(plain, std::vector<ModalitySpec>{{"vid", 11, sincos_3d(2, 2, 2, plain.dim), {}},
                                                  {"seq", 7, sincos_1d(5, plain.dim), vectors}});
  CHECK(count_parameters(*ignored) == egom2p_parameter_formula(plain, {11, 7}, {0, 3}));
  // A table of the wrong size is refused, naming the modality.
  EgoM2PConfig c = small_config();
  c.code_embeddings = true;
  CHECK_THROWS_WITH(EgoM2P(c, std::vector<ModalitySpec>{{"seq", 7, sincos_1d(5, c.dim), torch::randn({6, 3})}}),
                    Catch::Contains("seq code vectors"));
}

TEST_CASE("EgoM2P: model.attention_init mimetic starts each attention's keys as its queries", "[unit][egom2p]") {
  EgoM2PConfig c = small_config();
  const int64_t d = c.dim;
  // (query, key) weights of every attention: self-attention's fused qkv, cross-attention's q and kv.
  const auto pairs = [&c, d](EgoM2P& model) {
    std::vector<std::pair<at::Tensor, at::Tensor>> out;
    const auto params = model->named_parameters();
    const auto fused = [&](const std::string& name) {
      const at::Tensor w = params[name];
      out.emplace_back(w.narrow(0, 0, d), w.narrow(0, d, d));
    };
    for (int64_t i = 0; i < c.encoder_layers; ++i) fused(fmt::format("encoder.{}.attn.qkv.weight", i));
    for (int64_t i = 0; i < c.decoder_layers; ++i) {
      fused(fmt::format("decoder.{}.self_attn.qkv.weight", i));
      out.emplace_back(params[fmt::format("decoder.{}.cross_attn.q.weight", i)],
                       params[fmt::format("decoder.{}.cross_attn.kv.weight", i)].narrow(0, 0, d));
    }
    return out;
  };
  c.attention_init = "mimetic";
  EgoM2P mimetic = small_model(c);
  EgoM2P xavier = small_model();
  const auto m = pairs(mimetic), x = pairs(xavier);
  REQUIRE(m.size() == 6);  // 2 encoder self-attentions, 2 decoder self- and 2 cross-attentions
  REQUIRE(x.size() == 6);
  torch::NoGradGuard no_grad;
  torch::manual_seed(5);
  const at::Tensor tokens = torch::randn({40, d});
  const at::Tensor eye = torch::eye(40, at::kBool);
  for (size_t i = 0; i < m.size(); ++i) {
    CHECK(same(m[i].first, m[i].second, 0));
    CHECK_FALSE(same(x[i].first, x[i].second, 1e-3));
    // Scores q.k of 40 random tokens against each other: with keys as queries, a token scores
    // itself far above the others; with independent Xavier projections it does not.
    const auto self_margin = [&](const std::pair<at::Tensor, at::Tensor>& w) {
      const at::Tensor s = at::matmul(at::matmul(tokens, w.first.t()), at::matmul(tokens, w.second.t()).t());
      return (s.masked_select(eye).mean() - s.masked_select(eye.logical_not()).mean()).item<double>() /
             s.std().item<double>();
    };
    CHECK(self_margin(m[i]) > 2.0);
    CHECK(std::abs(self_margin(x[i])) < 1.0);
  }
  // A copy, not a tie: moving a query projection leaves its key projection where it was, so the
  // two train apart (the cross-attentions' q and kv are separate parameters that a tie would join).
  for (const auto& [query, key] : m) {
    const at::Tensor key_before = key.clone();
    query.add_(1.0);
    CHECK(torch::equal(key, key_before));
    CHECK_FALSE(same(query, key, 1e-3));
  }
  c.attention_init = "fancy";
  CHECK_THROWS_WITH(small_model(c), Catch::Contains("model.attention_init: 'fancy'"));
  EgoM2PConfig bad;
  try {
    ConfigReader::read(parse_config_text("attention_init: fancy\n", "m.yaml"), bad);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("m.yaml:1:17: attention_init"));
  }
}

TEST_CASE("EgoM2P: model.mlp_ratio sizes every block's MLP, model.register_tokens prepends learned context",
          "[unit][egom2p]") {
  EgoM2PConfig c = small_config();
  c.mlp = "gelu";
  c.mlp_ratio = 4;
  const int64_t four = count_parameters(*small_model(c));
  c.mlp_ratio = 2;
  const int64_t two = count_parameters(*small_model(c));
  // GELU: [D, r D] and [r D, D] per block, no biases; 2 + 2 blocks of D 24: hidden 96 against 48.
  CHECK(four - two == 4 * 2 * 24 * (96 - 48));
  CHECK(two == egom2p_parameter_formula(c, {11, 7}));

  c = small_config();
  c.register_tokens = 3;
  EgoM2P registers = small_model(c);
  CHECK(count_parameters(*registers) == count_parameters(*small_model()) + 3 * 24);
  CHECK(count_parameters(*registers) == egom2p_parameter_formula(c, {11, 7}));
  const TokenBatch b = batch();
  torch::NoGradGuard no_grad;
  const auto context = registers->encode(b);
  CHECK(context.values.size(1) == 3 + b.input_tokens.size(1));
  CHECK(context.valid.slice(1, 0, 3).all().item<bool>());
  // The decoder attends to them: other register values, another loss.
  const double before = registers->forward(b).loss.item<double>();
  at::Tensor registers_now = registers->named_parameters()["register_tokens"];
  registers_now.add_(torch::randn_like(registers_now));  // not a constant: the norms would remove it
  CHECK(registers->forward(b).loss.item<double>() != Approx(before).epsilon(1e-6));
}
