// The official camera and gaze tokenizers: fixtures of the official code
// (tests/fixtures/official/make_fixtures.py) give the same tokens and reconstructions here.
#include "models/official_vqvae.h"

#include <torch/torch.h>

#include "framework/io/npy_file.h"
#include "framework/io/torch_file.h"
#include "framework/runtime/error.h"
#include "tests/test_support.h"

namespace {
using namespace egom2p;
using namespace egom2p::models;

std::string fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/official/" + name;
}

std::shared_ptr<SequenceVqVae> import_vqvae(const std::string& name, OfficialVqVae* info_out = nullptr) {
  const std::string path = fixture(name);
  const PickleValue root = read_torch_pickle(path);
  const StateDict state = state_dict_of(*root.get("model"), path);
  const OfficialVqVae info = describe_official_vqvae(*root.get("args"), state, path);
  SequenceVqVaeOptions o;
  o.channels = info.channels, o.frames = info.frames, o.config = info.config;
  auto model = std::make_shared<SequenceVqVae>(o);
  load_official_vqvae_state(*model, info, state, path);
  model->eval();
  if (info_out) *info_out = info;
  return model;
}

}  // namespace

TEST_CASE("The official camera tokenizer's tokens and reconstruction of the real cam.npy", "[official]") {
  OfficialVqVae info;
  auto cam = import_vqvae("vqvae_cam.pth", &info);
  CHECK(info.config.dim == 64);
  CHECK(info.config.num_layers == 2);
  CHECK(info.config.num_heads == 1);
  CHECK(info.config.patch_size == 2);
  CHECK(info.channels == 9);
  const auto out = read_npz(fixture("vqvae_outputs.npz"));
  torch::NoGradGuard no_grad;
  const at::Tensor x = out.at("cam_canonical").to(at::kFloat).unsqueeze(0);
  const at::Tensor tokens = cam->encode(x, {});
  CHECK(at::equal(tokens[0], out.at("cam_tokens")));
  const at::Tensor recon = cam->decode(out.at("cam_tokens").unsqueeze(0))[0];
  CHECK((recon - out.at("cam_recon")).abs().max().item<double>() < 1e-5);
  CHECK(out.at("cam_recon").abs().max().item<double>() > 0.1);
}

TEST_CASE("The official gaze tokenizer's tokens and reconstruction of the real gaze.npy", "[official]") {
  auto gaze = import_vqvae("vqvae_gaze.pth");
  const auto out = read_npz(fixture("vqvae_outputs.npz"));
  torch::NoGradGuard no_grad;
  const at::Tensor in = out.at("gaze_input");  // the official encoder's input: (g - 0.5) / 0.5, then the mask
  const at::Tensor mask = in.select(1, 2) > 0;
  const at::Tensor x = (in.narrow(1, 0, 2) * 0.5 + 0.5).unsqueeze(0);
  CHECK(at::equal(gaze->encode(x, mask.unsqueeze(0))[0], out.at("gaze_tokens")));
  const at::Tensor recon = gaze->decode(out.at("gaze_tokens").unsqueeze(0))[0];
  CHECK((recon - out.at("gaze_recon")).abs().max().item<double>() < 1e-5);
}

TEST_CASE("An official tokenizer exports under its own names and shapes", "[official]") {
  auto cam = import_vqvae("vqvae_cam.pth");
  const std::string path = fixture("vqvae_cam.pth");
  const StateDict state = state_dict_of(*read_torch_pickle(path).get("model"), path);
  const auto exported = official_vqvae_state(*cam);
  REQUIRE(exported.size() == state.size());
  for (const auto& [key, t] : exported) {
    INFO(key);
    REQUIRE(state.count(key));
    CHECK(t.sizes() == state.at(key).sizes());
    if (key != "quantize._codebook.initted") CHECK(at::equal(t, state.at(key).to(at::kFloat)));
  }
}

TEST_CASE("A tokenizer checkpoint of another kind is refused with what is wrong", "[official]") {
  const std::string path = fixture("vqvae_cam.pth");
  const PickleValue root = read_torch_pickle(path);
  const StateDict state = state_dict_of(*root.get("model"), path);
  const PickleValue memcodes = make_namespace({{"domain", PickleValue::string("cam")},
                                               {"quantizer_type", PickleValue::string("memcodes")},
                                               {"norm_codes", PickleValue::boolean(true)}});
  CHECK_THROWS_WITH(describe_official_vqvae(memcodes, state, path), Catch::Contains("quantizer 'memcodes'"));
  const PickleValue rgb = make_namespace({{"domain", PickleValue::string("rgb")}});
  CHECK_THROWS_WITH(describe_official_vqvae(rgb, state, path), Catch::Contains("domain 'rgb'"));
  CHECK_THROWS_WITH(describe_official_vqvae(make_namespace({}), state, path), Catch::Contains("have no 'domain'"));
  OfficialVqVae info = describe_official_vqvae(*root.get("args"), state, path);
  SequenceVqVaeOptions o;
  o.channels = 9, o.frames = 60, o.config = info.config;
  SequenceVqVae model(o);
  StateDict partial = state;
  partial.erase("decoder.out_proj.weight");
  partial["decoder.extra.weight"] = at::zeros({1});
  CHECK_THROWS_WITH(load_official_vqvae_state(model, info, partial, path),
                    Catch::Contains("missing keys: decoder.out_proj.weight; unexpected keys: decoder.extra.weight"));
}
