// The official EgoM2P checkpoint layout: fixtures written by the official code
// (tests/fixtures/official/make_fixtures.py) are read, run and written back exactly.
#include "models/official_egom2p.h"

#include <torch/torch.h>

#include <fstream>
#include <random>

#include "framework/io/npy_file.h"
#include "framework/io/torch_file.h"
#include "framework/io/zip_archive.h"
#include "framework/runtime/error.h"
#include "models/egom2p_generator.h"
#include "models/sincos_posemb.h"
#include "tests/test_support.h"

namespace {
using namespace egom2p;
using namespace egom2p::models;

std::string fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/" + name;
}

struct Imported {
  OfficialModel info;
  EgoM2P model{nullptr};
};

Imported import_fixture(const std::string& name) {
  const std::string path = fixture(name);
  const PickleValue root = read_torch_pickle(path);
  const StateDict state = state_dict_of(*root.get("model"), path);
  Imported out{describe_official_model(*root.get("args"), state, path)};
  std::vector<ModalitySpec> specs;
  for (const auto& m : out.info.modalities)
    specs.emplace_back(m.name, m.vocab_size, at::zeros({m.num_tokens, out.info.config.dim}));
  out.model = EgoM2P(out.info.config, std::move(specs));
  load_official_state(*out.model, state, path);
  out.model->eval();
  return out;
}

int64_t index_of(const EgoM2P& model, const std::string& name) {
  const auto& mods = model->modalities();
  for (size_t i = 0; i < mods.size(); ++i)
    if (mods[i].name == name) return static_cast<int64_t>(i);
  FAIL("no modality " << name);
  return -1;
}

/// The model's logits for `target` at `positions` (no decoded tokens yet), conditioned on `inputs`.
at::Tensor first_step_logits(EgoM2P& model, const std::vector<std::pair<std::string, at::Tensor>>& inputs,
                             const std::string& target, const at::Tensor& positions) {
  torch::NoGradGuard no_grad;
  ClipTokens conditions(model->modalities().size());
  for (const auto& [name, tokens] : inputs)
    conditions[static_cast<size_t>(index_of(model, name))] = tokens.reshape({-1}).to(at::kLong);
  const int64_t t = index_of(model, target);
  const int64_t n = model->modalities()[static_cast<size_t>(t)].posemb.size(0);
  std::vector<int64_t> chosen(positions.data_ptr<int64_t>(), positions.data_ptr<int64_t>() + positions.numel());
  Generator gen(model);
  const TokenBatch batch = gen.step_batch({conditions}, t, at::zeros({1, n}, at::kLong), {{}}, {chosen}, false);
  return model->forward(batch).logits[static_cast<size_t>(t)];
}

}  // namespace

TEST_CASE("An official checkpoint's architecture comes from its args and tensors", "[official]") {
  const Imported swiglu = import_fixture("egom2p_swiglu.pth");
  const EgoM2PConfig& c = swiglu.info.config;
  CHECK(swiglu.info.name == "egom2p_fixture_2e_2d_swiglu_nobias");
  CHECK(c.dim == 192);
  CHECK(c.heads == 3);  // an unofficial size: 64 channels per head
  CHECK(c.encoder_layers == 2);
  CHECK(c.decoder_layers == 2);
  CHECK(c.mlp == "swiglu");
  CHECK_FALSE(c.bias);
  CHECK_FALSE(c.norm_bias);
  CHECK(c.context_bias);
  CHECK_FALSE(c.tie_heads);
  REQUIRE(swiglu.info.modalities.size() == 4);
  CHECK(swiglu.info.modalities[0].name == "cam");
  CHECK(swiglu.info.modalities[0].vocab_size == 256);
  CHECK(swiglu.info.modalities[0].num_tokens == 30);
  CHECK(swiglu.info.modalities[3].name == "rgb");
  CHECK(swiglu.info.modalities[3].vocab_size == 320);
  CHECK(swiglu.info.modalities[3].num_tokens == 5120);
  const Imported gelu = import_fixture("egom2p_gelu.pth");
  CHECK(gelu.info.config.mlp == "gelu");
  CHECK(gelu.info.config.bias);
  CHECK(gelu.info.config.norm_bias);
  CHECK(gelu.info.modalities.size() == 2);
}

TEST_CASE("The imported official model's logits equal the official forward's", "[official]") {
  Imported m = import_fixture("egom2p_swiglu.pth");
  const auto out = read_npz(fixture("egom2p_outputs.npz"));
  const at::Tensor rgb = out.at("rgb_tokens");
  SECTION("rgb -> cam, the first of 3 steps") {
    const at::Tensor logits = first_step_logits(m.model, {{"rgb", rgb}}, "cam", out.at("rgb2cam_positions"));
    const at::Tensor expected = out.at("rgb2cam_logits");
    REQUIRE(logits.sizes() == expected.sizes());
    CHECK((logits - expected).abs().max().item<double>() < 1e-4);
    CHECK(expected.abs().max().item<double>() > 0.1);  // not a trivially small output
  }
  SECTION("rgb -> depth, the first of 3 steps (1707 positions)") {
    const at::Tensor logits = first_step_logits(m.model, {{"rgb", rgb}}, "depth", out.at("rgb2depth_positions"));
    const at::Tensor expected = out.at("rgb2depth_logits");
    REQUIRE(logits.sizes() == expected.sizes());
    CHECK((logits - expected).abs().max().item<double>() < 1e-4);
  }
  SECTION("gaze -> cam with the GELU model (biases, LayerNorm biases)") {
    Imported g = import_fixture("egom2p_gelu.pth");
    const at::Tensor logits =
        first_step_logits(g.model, {{"gaze", out.at("gaze_tokens")}}, "cam", out.at("gaze2cam_positions"));
    const at::Tensor expected = out.at("gaze2cam_logits");
    REQUIRE(logits.sizes() == expected.sizes());
    CHECK((logits - expected).abs().max().item<double>() < 1e-4);
  }
}

TEST_CASE("This project's fixed positions are the official ones", "[official]") {
  const std::string path = fixture("egom2p_swiglu.pth");
  const StateDict state = state_dict_of(*read_torch_pickle(path).get("model"), path);
  const at::Tensor video = state.at("encoder_embeddings.tok_rgb.pos_emb")[0];
  const at::Tensor seq = state.at("encoder_embeddings.tok_cam.pos_emb")[0];
  CHECK((sincos_3d(5, 32, 32, 192) - video).abs().max().item<double>() < 1e-5);
  CHECK((sincos_1d(30, 192) - seq).abs().max().item<double>() < 1e-5);
}

TEST_CASE("Official model names follow the official sizes, and other layouts are refused", "[official]") {
  EgoM2PConfig c;
  c.dim = 768, c.heads = 12, c.encoder_layers = 12, c.decoder_layers = 12;
  c.tie_heads = false, c.context_bias = true;
  CHECK(official_model_name(c) == "egom2p_base_12e_12d_swiglu_nobias");
  CHECK(official_name_matches("egom2p_base_12e_12d_swiglu_nobias", c));
  CHECK_FALSE(official_name_matches("egom2p_base_12e_12d_gelu", c));
  CHECK_FALSE(official_name_matches("egom2p_small_12e_12d_swiglu_nobias", c));  // 512 wide
  c.mlp = "gelu", c.bias = true, c.norm_bias = true;
  CHECK(official_model_name(c) == "egom2p_base_12e_12d_gelu");
  EgoM2PConfig tied = c;
  tied.tie_heads = true;
  CHECK_THROWS_AS(official_model_name(tied), UsageError);
  EgoM2PConfig narrow = c;
  narrow.dim = 256, narrow.heads = 4;
  CHECK_THROWS_WITH(official_model_name(narrow), Catch::Contains("width 256 is none of the official sizes"));
  EgoM2PConfig half = c;
  half.norm_bias = false;  // a GELU model without LayerNorm biases is no official one
  CHECK_THROWS_AS(official_model_name(half), UsageError);
}

TEST_CASE("An official checkpoint without the model's name, or of a variant not supported, is refused", "[official]") {
  const std::string path = fixture("egom2p_gelu.pth");
  const PickleValue root = read_torch_pickle(path);
  const StateDict state = state_dict_of(*root.get("model"), path);
  const PickleValue no_args = make_namespace({{"in_domains", PickleValue::list()}});
  CHECK_THROWS_WITH(describe_official_model(no_args, state, path), Catch::Contains("name no model (args.model"));
  const PickleValue qknorm =
      make_namespace({{"model", PickleValue::string("egom2p_base_12e_12d_swiglu_qknorm_nobias")}});
  CHECK_THROWS_WITH(describe_official_model(qknorm, state, path), Catch::Contains("qk-norm and causal-decoder"));
  const PickleValue other = make_namespace({{"model", PickleValue::string("fm_base_12e_12d_swiglu_nobias")}});
  CHECK_THROWS_WITH(describe_official_model(other, state, path), Catch::Contains("is not an official EgoM2P name"));
  StateDict one_sided = state;
  for (auto it = one_sided.begin(); it != one_sided.end();)
    it = it->first.rfind("decoder_embeddings.tok_gaze.", 0) == 0 ? one_sided.erase(it) : std::next(it);
  CHECK_THROWS_WITH(describe_official_model(*root.get("args"), one_sided, path),
                    Catch::Contains("encoder modalities [tok_cam, tok_gaze] and decoder modalities [tok_cam] differ"));
}

TEST_CASE("Official sampling reproduces the official generate() token for token", "[official]") {
  Imported m = import_fixture("egom2p_swiglu.pth");
  const auto out = read_npz(fixture("egom2p_outputs.npz"));
  ClipTokens conditions(m.model->modalities().size());
  conditions[static_cast<size_t>(index_of(m.model, "rgb"))] = out.at("rgb_tokens").reshape({-1}).to(at::kLong);
  GenerationOptions o;  // the official eval scripts' settings
  o.cfg = 2.0, o.temperature = 0.01, o.top_p = 0.8, o.seed = 0, o.sampling = "official";
  Generator gen(m.model);
  SECTION("rgb -> cam, 3 steps") {
    o.steps = 3;
    const at::Tensor codes = gen.generate({conditions}, index_of(m.model, "cam"), o)[0];
    CHECK(at::equal(codes, out.at("rgb2cam_decoded")));
  }
  SECTION("rgb -> gaze, 5 steps") {
    o.steps = 5;
    const at::Tensor codes = gen.generate({conditions}, index_of(m.model, "gaze"), o)[0];
    CHECK(at::equal(codes, out.at("rgb2gaze_decoded")));
  }
  SECTION("another seed decodes other tokens") {
    o.steps = 3, o.seed = 1;
    const at::Tensor codes = gen.generate({conditions}, index_of(m.model, "cam"), o)[0];
    CHECK_FALSE(at::equal(codes, out.at("rgb2cam_decoded")));
  }
}

TEST_CASE("The official top-p keeps the entry that crosses p and drops the rest", "[official]") {
  // probabilities 0.5, 0.3, 0.2 (as logits): p 0.7 keeps 0.5 and 0.3 (0.5 < 0.7, 0.8 > 0.7), drops
  // 0.2.
  const at::Tensor logits = at::tensor({std::log(0.2), std::log(0.5), std::log(0.3)}, at::kFloat).unsqueeze(0);
  const at::Tensor kept = official_top_p_filter(logits, 0.7);
  CHECK(std::isinf(kept[0][0].item<float>()));
  CHECK_FALSE(std::isinf(kept[0][1].item<float>()));
  CHECK_FALSE(std::isinf(kept[0][2].item<float>()));
  CHECK_FALSE(std::isinf(official_top_p_filter(logits, 0.1)[0][1].item<float>()));  // the first always stays
  CHECK(std::isinf(official_top_p_filter(logits, 0.1)[0][2].item<float>()));
}

TEST_CASE("Mutated official checkpoints end in a clear error, never a crash", "[official]") {
  // The GELU fixture with bytes of its pickle overwritten (the archive rebuilt around it, so its
  // checksums hold and the change reaches the tensor rebuilds and the key mapping), or cut short.
  const std::string path = fixture("egom2p_gelu.pth");
  const ZipReader zip(path);
  egom2p::test::TempDir tmp;
  const std::string mutated = (tmp / "case.pth").string();
  std::mt19937_64 rng(7);
  int imported = 0, refused = 0;
  for (int c = 0; c < 120; ++c) {
    ZipWriter out;
    for (const ZipEntry& e : zip.entries()) {
      std::string data = zip.read(e);
      if (e.name.size() > 8 && e.name.compare(e.name.size() - 8, 8, "data.pkl") == 0) {
        if (c % 4 == 0) data.resize(rng() % data.size());
        for (int i = 0; i < 1 + c % 3; ++i) data[rng() % data.size()] = static_cast<char>(rng() % 256);
      }
      out.add(e.name, std::move(data));
    }
    out.write(mutated);
    try {
      const PickleValue root = read_torch_pickle(mutated);
      EGOM2P_CHECK(root.is(PickleValue::Kind::kDict) && root.get("model") && root.get("args"), DataError, "no model");
      const StateDict state = state_dict_of(*root.get("model"), mutated);
      const OfficialModel info = describe_official_model(*root.get("args"), state, mutated);
      std::vector<ModalitySpec> specs;
      for (const auto& m : info.modalities)
        specs.emplace_back(m.name, m.vocab_size, at::zeros({m.num_tokens, info.config.dim}));
      EgoM2P model(info.config, std::move(specs));
      load_official_state(*model, state, mutated);
      ++imported;  // a change that keeps the structure valid (a string's letter, a number)
    } catch (const egom2p::Error&) {
      ++refused;
    }
  }
  CHECK(imported + refused == 120);
  CHECK(refused > 30);
}
