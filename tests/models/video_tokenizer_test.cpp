#include "models/video_tokenizer.h"
#include "framework/training/autocast_scope.h"
#include "models/cosmos_tokenizer.h"
#include "models/torchscript_tokenizer.h"
#include "tests/test_support.h"

#include <ATen/autocast_mode.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <functional>

using namespace egom2p;
using namespace egom2p::models;

namespace {
VideoTokenizerOptions tiny(int64_t channels) {
  VideoTokenizerOptions o;
  o.channels = channels;
  o.config = VideoTokenizerConfig::for_profile(Profile::kTiny);
  o.config.channels = 8;  // small enough for a unit test
  return o;
}
// Two tokenizers of the same weights, the second with `change` applied to its options.
std::pair<std::unique_ptr<VideoTokenizer>, std::unique_ptr<VideoTokenizer>> same_weights(
    VideoTokenizerOptions o, uint64_t seed, const std::function<void(VideoTokenizerOptions&)>& change) {
  torch::manual_seed(seed);
  auto first = std::make_unique<VideoTokenizer>(o);
  change(o);
  torch::manual_seed(seed);
  auto second = std::make_unique<VideoTokenizer>(o);
  first->eval();
  second->eval();
  return {std::move(first), std::move(second)};
}
}  // namespace

TEST_CASE("video tokenizer: token grid, code range and decoded shape (tiny profile)", "[unit][video_tokenizer]") {
  torch::manual_seed(0);
  VideoTokenizer tok(tiny(3));
  tok.eval();
  torch::NoGradGuard g;
  CHECK(tok.grid() == std::vector<int64_t>{5, 8, 8});
  CHECK(tok.codebook_size() == 1000);
  const at::Tensor x = torch::rand({2, 16, 3, 64, 64}) * 2 - 1;
  const at::Tensor tokens = tok.encode(x, torch::ones({2, 16}, torch::kBool));
  CHECK(tokens.sizes() == at::IntArrayRef({2, 320}));
  CHECK(tokens.min().item<int64_t>() >= 0);
  CHECK(tokens.max().item<int64_t>() < 1000);
  CHECK(tok.decode(tokens).sizes() == x.sizes());
  // Causal: the first latent frame depends on frame 0 only.
  at::Tensor x2 = x.clone();
  x2.narrow(1, 1, 15).uniform_(-1, 1);
  const at::Tensor t2 = tok.encode(x2, {});
  CHECK(t2.view({2, 5, 64}).select(1, 0).equal(tokens.view({2, 5, 64}).select(1, 0)));
}

TEST_CASE("video tokenizer: the cells network codes each latent cell from that cell's pixels alone",
          "[unit][video_tokenizer]") {
  // The cell layout first: cells_to_bands inverts bands_to_cells exactly.
  const at::Tensor bands = torch::randn({2, 192, 5, 16, 16});
  const at::Tensor cells = bands_to_cells(bands, 2);
  CHECK(cells.sizes() == at::IntArrayRef({2, 5, 8, 8, 768}));
  CHECK(cells_to_bands(cells, 2).equal(bands));
  CHECK_THROWS_AS(bands_to_cells(torch::randn({1, 3, 5, 15, 16}), 2), DataError);
  CHECK_THROWS_WITH(cells_to_bands(torch::randn({1, 5, 8, 8, 766}), 2),
                    Catch::Contains("expected [B, t, h, w, K * 4] cells"));

  torch::manual_seed(0);
  VideoTokenizerOptions o = tiny(3);
  o.config.network = "cells";
  o.config.cell_hidden = 32;
  VideoTokenizer tok(o);
  tok.eval();
  torch::NoGradGuard g;
  CHECK(tok.grid() == std::vector<int64_t>{5, 8, 8});
  CHECK(tok.parameters().size() == 8);  // two linear layers each way; no conv network
  // Untrained latents sit near 0 and round to one code; spread them over the levels.
  tok.named_parameters()["cells.enc_out.weight"].mul_(50);
  const at::Tensor x = torch::rand({1, 16, 3, 64, 64}) * 2 - 1;
  const at::Tensor tokens = tok.encode(x, {});
  REQUIRE(tokens.sizes() == at::IntArrayRef({1, 320}));
  CHECK(tok.decode(tokens).sizes() == x.sizes());
  // Frames 5-8 of the 8 x 8 block at row 2, column 5 are latent frame 2's cell (2, 5); frame 0
  // is latent frame 0's alone. Changing them changes those two tokens and no other, and the
  // reconstruction only inside those blocks.
  at::Tensor y = x.clone();
  y.narrow(1, 5, 4).narrow(3, 16, 8).narrow(4, 40, 8).fill_(1);
  y.narrow(1, 0, 1).narrow(3, 0, 8).narrow(4, 0, 8).fill_(-1);
  const at::Tensor y_tokens = tok.encode(y, {});
  const at::Tensor moved = y_tokens.ne(tokens).view({5, 8, 8});
  at::Tensor expected = torch::zeros({5, 8, 8}, torch::kBool);
  expected[2][2][5] = true;
  expected[0][0][0] = true;
  CHECK(moved.equal(expected));
  const at::Tensor changed = (tok.decode(y_tokens) - tok.decode(tokens)).abs().sum(2).gt(0)[0];  // [16, 64, 64]
  at::Tensor inside = torch::zeros({16, 64, 64}, torch::kBool);
  inside.narrow(0, 5, 4).narrow(1, 16, 8).narrow(2, 40, 8).fill_(true);
  inside.narrow(0, 0, 1).narrow(1, 0, 8).narrow(2, 0, 8).fill_(true);
  CHECK(changed.equal(inside));
}

TEST_CASE("video tokenizer: code vectors are the FSQ level coordinates of each code", "[unit][video_tokenizer]") {
  VideoTokenizer tok(tiny(3));
  const at::Tensor v = tok.code_vectors();
  const std::vector<int64_t> levels = tok.options().config.fsq_levels;
  REQUIRE(v.sizes() == at::IntArrayRef({1000, static_cast<int64_t>(levels.size())}));
  CHECK(v.min().item<double>() >= -1.0);
  CHECK(v.max().item<double>() <= 1.0);
  // Every code its own point; along each dimension exactly its level count of values.
  CHECK(std::get<0>(at::unique_dim(v, 0)).size(0) == 1000);
  for (size_t d = 0; d < levels.size(); ++d)
    CHECK(std::get<0>(at::_unique(v.select(1, static_cast<int64_t>(d)))).numel() == levels[d]);
}

TEST_CASE("video tokenizer: encode_precision bf16 gives nearly the fp32 tokens, fp32 ignores the caller's autocast",
          "[unit][video_tokenizer]") {
  VideoTokenizerOptions o = tiny(3);
  o.config.attention_resolutions = {8};  // the attention's softmax under autocast too
  auto [fp32_tokenizer, bf16_tokenizer] = same_weights(o, 3, [](auto& c) { c.config.encode_precision = "bf16"; });
  VideoTokenizer& fp32 = *fp32_tokenizer;
  VideoTokenizer& bf16 = *bf16_tokenizer;
  torch::NoGradGuard g;
  const at::Tensor x = torch::rand({2, 16, 3, 64, 64}) * 2 - 1;
  const at::Tensor a = fp32.encode(x, {});
  {
    AutocastScope caller(true);
    CHECK(fp32.encode(x, {}).equal(a));  // the tokenizer's own precision, not the caller's
    CHECK(at::autocast::is_cpu_enabled());
  }
  const at::Tensor b = bf16.encode(x, {});
  CHECK_FALSE(at::autocast::is_cpu_enabled());  // restored after the bf16 encode
  CHECK(b.sizes() == a.sizes());
  const double agree = a.eq(b).to(at::kFloat).mean().item<double>();
  INFO("tokens equal to fp32's: " << agree);
  CHECK(agree > 0.9);
}

TEST_CASE("video tokenizer: depth replicated to 3 channels, invalid pixels excluded from the loss",
          "[unit][video_tokenizer]") {
  torch::manual_seed(1);
  VideoTokenizerOptions o = tiny(1);
  o.config.input_channels = 3;
  o.config.ssim_weight = 0;
  VideoTokenizer tok(o);
  const at::Tensor x = torch::rand({1, 16, 1, 64, 64}) * 2 - 1;
  at::Tensor mask = torch::ones({1, 16, 1, 64, 64}, torch::kBool);
  mask.narrow(3, 0, 32).fill_(false);
  const double l = tok.loss(x, mask).total.item<double>();
  // Changing invalid pixels of the target changes neither the input nor the loss.
  at::Tensor x2 = x.clone();
  x2.narrow(3, 0, 32).fill_(0.9);
  CHECK(tok.loss(x2, mask).total.item<double>() == Approx(l).epsilon(1e-6));
  CHECK(tok.forward(x, mask).reconstruction.sizes() == x.sizes());
}

namespace {
// A TorchScript pair the test writes itself: the encoder maps a clip to its mean grey level as
// one of 1000 indices (on every grid cell), the decoder paints that level back.
std::string save_script(const std::string& path, const std::string& source) {
  torch::jit::Module m("m");
  m.define(source);
  m.save(path);
  return path;
}
const char* kEncoder = R"(
def forward(self, x):
    m = x.mean(dim=[1, 2, 3, 4])
    idx = torch.round((m + 1.0) / 2.0 * 999.0).long()
    return (idx.view([-1, 1, 1, 1]).expand([x.size(0), 5, 8, 8]), x)
)";
const char* kDecoder = R"(
def forward(self, idx):
    v = idx[:, 0, 0, 0].float() / 999.0 * 2.0 - 1.0
    return v.view([-1, 1, 1, 1, 1]).expand([idx.size(0), 3, 17, 64, 64])
)";
}  // namespace

TEST_CASE("torchscript tokenizer: a user-supplied pair is checked at load and used", "[unit][video_tokenizer]") {
  const test::TempDir dir;
  TorchScriptTokenizerOptions o;
  o.encoder_path = save_script((dir.path() / "encoder.jit").string(), kEncoder);
  o.decoder_path = save_script((dir.path() / "decoder.jit").string(), kDecoder);
  o.grid = {5, 8, 8};
  o.codebook_size = 1000;
  TorchScriptTokenizer tok(o);
  const at::Tensor x = torch::full({2, 16, 3, 64, 64}, 0.25f);
  const at::Tensor rec = tok.decode(tok.encode(x, {}));
  CHECK(rec.sizes() == x.sizes());
  CHECK(rec.sub(0.25).abs().max().item<float>() < 1.5e-3f);
  CHECK_THROWS_WITH(tok.loss(x, {}), Catch::Contains("inference-only"));

  SECTION("an encoder of another grid") {
    TorchScriptTokenizerOptions bad = o;
    bad.grid = {5, 4, 4};
    CHECK_THROWS_WITH(TorchScriptTokenizer(bad),
                      Catch::Contains("encoder.jit") && Catch::Contains("expected integer indices [1, 5, 4, 4]"));
  }
  SECTION("a missing file, and a file that is no TorchScript") {
    TorchScriptTokenizerOptions bad = o;
    bad.decoder_path = (dir.path() / "nope.jit").string();
    CHECK_THROWS_WITH(TorchScriptTokenizer(bad), Catch::Contains("nope.jit: no such TorchScript decoder"));
    std::ofstream((dir.path() / "junk.jit").string()) << "not a zip archive";
    bad.decoder_path = (dir.path() / "junk.jit").string();
    CHECK_THROWS_WITH(TorchScriptTokenizer(bad), Catch::Contains("junk.jit: cannot load as a TorchScript decoder"));
  }
  SECTION("a decoder whose operator fails at run time") {
    TorchScriptTokenizerOptions bad = o;
    bad.decoder_path = save_script((dir.path() / "broken.jit").string(), R"(
def forward(self, idx):
    return idx.view([7, 7, 7])
)");
    CHECK_THROWS_WITH(TorchScriptTokenizer(bad), Catch::Contains("broken.jit: the TorchScript decoder failed"));
  }
}

TEST_CASE("video tokenizer: a user-supplied TorchScript feature network adds a perceptual loss",
          "[unit][video_tokenizer]") {
  const test::TempDir dir;
  const std::string path = save_script((dir.path() / "features.pt").string(), R"(
def forward(self, x):
    return torch.tanh(x[:, :, ::4, ::4]) * 2.0
)");
  VideoTokenizerOptions o = tiny(3);
  o.config.perceptual_weight = 0.5;
  VideoTokenizer tok(o);
  tok.set_feature_network(load_feature_network(path, 64, 64));
  const TokenizerLoss l = tok.loss(torch::rand({1, 16, 3, 64, 64}) * 2 - 1, {});
  REQUIRE(l.stats.count("perceptual") == 1);
  // The term by hand on a known reconstruction: the MSE of the two feature maps.
  torch::manual_seed(3);
  const at::Tensor x = torch::rand({1, 4, 3, 64, 64}) * 2 - 1, rec = torch::rand({1, 4, 3, 64, 64}) * 2 - 1;
  const auto features = [](const at::Tensor& v) {
    return torch::tanh(v.reshape({4, 3, 64, 64}).slice(2, 0, 64, 4).slice(3, 0, 64, 4)) * 2.0;
  };
  const double expected = (features(rec) - features(x)).pow(2).mean().item<double>();
  auto network = load_feature_network(path, 64, 64);
  const TokenizerLoss direct = video_reconstruction_loss(o.config, x, {}, rec, torch::zeros({1, 10}, torch::kLong),
                                                         tok.codebook_size(), network.get(), false);
  CHECK(direct.stats.at("perceptual") == Approx(expected).epsilon(1e-6));
  const std::string broken = save_script((dir.path() / "broken.pt").string(), R"(
def forward(self, x):
    return x.view([5, 5, 5])
)");
  CHECK_THROWS_WITH(load_feature_network(broken, 64, 64), Catch::Contains("broken.pt: the feature network failed"));
}

TEST_CASE("video tokenizer: the base profile with network cosmos has Cosmos DV4x8x8's exact parameter counts",
          "[unit][video_tokenizer]") {
  // NVIDIA's code (cosmos_tokenizer.networks, the DV config at spatial 8, temporal 4) counts
  // 46324102 parameters in encoder + quant_conv and 66148080 in post_quant_conv + decoder.
  VideoTokenizerOptions o;
  o.height = o.width = 256;
  o.config = VideoTokenizerConfig::for_profile(Profile::kBase);
  o.config.network = "cosmos";
  CosmosTokenizer cosmos(o);
  CHECK(cosmos.grid() == std::vector<int64_t>{5, 32, 32});
  CHECK(cosmos.codebook_size() == 64000);
  const auto count = [](const torch::nn::Module& m) {
    int64_t encoder = 0, decoder = 0;
    for (const auto& p : m.named_parameters()) {
      const std::string& k = p.key();
      (k.rfind("enc", 0) == 0 || k.rfind("quant_conv", 0) == 0 ? encoder : decoder) += p.value().numel();
    }
    return std::pair{encoder, decoder};
  };
  CHECK(count(cosmos) == std::pair<int64_t, int64_t>{46324102, 66148080});
  // egom2p's conv network at the same widths: the same grid and codes, its own layers.
  o.config.network = "conv";
  VideoTokenizer conv(o);
  CHECK(conv.grid() == std::vector<int64_t>{5, 32, 32});
  CHECK(conv.codebook_size() == 64000);
}

TEST_CASE("video tokenizer loss: l1_weight and gradient_weight weigh the L1 and the image-gradient terms",
          "[unit][video_tokenizer]") {
  VideoTokenizerConfig c = VideoTokenizerConfig::for_profile(Profile::kTiny);
  c.ssim_weight = 0;
  torch::manual_seed(5);
  const at::Tensor x = torch::rand({2, 4, 3, 8, 8}) * 2 - 1;
  const at::Tensor rec = torch::rand({2, 4, 3, 8, 8}) * 2 - 1;
  const at::Tensor indices = torch::zeros({2, 10}, torch::kLong);
  // By hand: the mean absolute error, and that of the horizontal and vertical pixel differences.
  const double l1 = (rec - x).abs().mean().item<double>();
  double gradient = 0;
  for (int64_t dim : {3, 4}) {
    const int64_t n = x.size(dim);
    const at::Tensor dr = rec.narrow(dim, 1, n - 1) - rec.narrow(dim, 0, n - 1);
    const at::Tensor dx = x.narrow(dim, 1, n - 1) - x.narrow(dim, 0, n - 1);
    gradient += (dr - dx).abs().mean().item<double>();
  }
  c.l1_weight = 2.0;
  c.gradient_weight = 0;
  TokenizerLoss l = video_reconstruction_loss(c, x, {}, rec, indices, 1000, nullptr, false);
  CHECK(l.reconstruction.item<double>() == Approx(l1).epsilon(1e-6));
  CHECK(l.total.item<double>() == Approx(2 * l1).epsilon(1e-6));
  CHECK(l.stats.count("gradient") == 0);
  c.l1_weight = 0.5;
  c.gradient_weight = 3.0;
  l = video_reconstruction_loss(c, x, {}, rec, indices, 1000, nullptr, false);
  CHECK(l.stats.at("gradient") == Approx(gradient).epsilon(1e-6));
  CHECK(l.total.item<double>() == Approx(0.5 * l1 + 3 * gradient).epsilon(1e-6));
}

TEST_CASE("video tokenizer: decode_precision bf16 decodes nearly the fp32 video, in fp32", "[unit][video_tokenizer]") {
  auto [fp32_tokenizer, bf16_tokenizer] = same_weights(tiny(3), 4, [](auto& c) { c.config.decode_precision = "bf16"; });
  VideoTokenizer& fp32 = *fp32_tokenizer;
  VideoTokenizer& bf16 = *bf16_tokenizer;
  torch::NoGradGuard g;
  const at::Tensor tokens = fp32.encode(torch::rand({1, 16, 3, 64, 64}) * 2 - 1, {});
  const at::Tensor a = fp32.decode(tokens), b = bf16.decode(tokens);
  CHECK(b.scalar_type() == at::kFloat);
  CHECK_FALSE(at::autocast::is_cpu_enabled());  // restored after the bf16 decode
  const double diff = (a - b).abs().mean().item<double>(), scale = a.abs().mean().item<double>();
  INFO("mean |fp32 - bf16| " << diff << " of mean |fp32| " << scale);
  CHECK(diff > 0);             // bf16 did run
  CHECK(diff < 0.05 * scale);  // and is close
}
