// NVIDIA's Cosmos DV tokenizer read from TorchScript archives: fixtures of the official code
// (tests/fixtures/cosmos/make_fixtures.py: reduced-width DV4x8x8 and DV8x16x16 networks traced to
// encoder.jit / decoder.jit as the release ships them) give the official ids and decoded videos.
#include "models/official_cosmos.h"

#include <torch/torch.h>

#include <algorithm>

#include "framework/io/npy_file.h"
#include "framework/runtime/error.h"
#include "tests/newer_archive.h"
#include "tests/test_support.h"

namespace {
using namespace egom2p;
using namespace egom2p::models;

std::string cosmos_fixture(const std::string& name) {
  return std::string(EGOM2P_SOURCE_DIR) + "/tests/fixtures/cosmos/" + name;
}

struct Imported {
  OfficialCosmos info;
  std::shared_ptr<CosmosTokenizer> tokenizer;
};

Imported import_cosmos(const std::string& encoder, const std::string& decoder, int64_t spatial, int64_t temporal,
                       int64_t side = 64, int64_t modality_channels = 3) {
  const ScriptArchive enc = read_script_archive(encoder);
  const ScriptArchive dec = read_script_archive(decoder);
  Imported out;
  out.info = describe_official_cosmos(enc, dec, spatial, temporal);
  VideoTokenizerOptions o;
  o.channels = modality_channels;
  o.frames = 16;
  o.height = o.width = side;
  o.config = out.info.config;
  o.config.input_channels = out.info.in_channels;
  out.tokenizer = std::make_shared<CosmosTokenizer>(o);
  load_official_cosmos_state(*out.tokenizer, enc, dec);
  out.tokenizer->eval();
  return out;
}

Imported import_cosmos(const std::string& dir, int64_t spatial, int64_t temporal) {
  return import_cosmos(cosmos_fixture(dir + "/encoder.jit"), cosmos_fixture(dir + "/decoder.jit"), spatial, temporal);
}

// uint8 frames [T, H, W, 3] -> the rgb signal [1, T, 3, H, W] in [-1, 1].
at::Tensor rgb_signal(const at::Tensor& frames) {
  return frames.to(at::kFloat).div(127.5).sub(1.0).permute({0, 3, 1, 2}).unsqueeze(0);
}

void check_network(const std::string& name, const Imported& m) {
  const auto out = read_npz(cosmos_fixture("outputs.npz"));
  torch::NoGradGuard no_grad;
  const at::Tensor ids = m.tokenizer->encode_ids(rgb_signal(out.at(name + "_input")), {});
  const at::Tensor expected = out.at(name + "_ids").to(at::kLong);
  REQUIRE(ids[0].sizes() == expected.sizes());
  const double agree = ids[0].eq(expected).to(at::kDouble).mean().item<double>();
  INFO(name << ": " << agree * 100 << "% of the ids agree");
  CHECK(agree == 1.0);
  const at::Tensor raw = m.tokenizer->decode_window(expected.unsqueeze(0))[0];
  const at::Tensor official = out.at(name + "_raw");
  REQUIRE(raw.sizes() == official.sizes());
  const double diff = (raw - official).abs().max().item<double>();
  INFO(name << ": decoded max abs difference " << diff);
  CHECK(diff < 1e-4);
  CHECK(official.abs().max().item<double>() > 1.0);
}

void check_network(const std::string& name, int64_t spatial, int64_t temporal) {
  check_network(name, import_cosmos(name, spatial, temporal));
}

}  // namespace

TEST_CASE("Cosmos DV4x8x8 from encoder.jit / decoder.jit: the official ids and decoded video", "[cosmos]") {
  const Imported m = import_cosmos("dv4x8x8", 8, 4);
  CHECK(m.info.config.channels == 8);
  CHECK(m.info.config.channel_mult == std::vector<int64_t>{2, 4, 4});
  CHECK(m.info.config.encoder_blocks == 2);
  CHECK(m.info.config.z_channels == 16);
  CHECK(m.info.config.resolution == 1024);
  CHECK(m.info.config.fsq_levels == std::vector<int64_t>{8, 8, 8, 5, 5, 5});
  CHECK(m.tokenizer->grid() == std::vector<int64_t>{5, 8, 8});
  check_network("dv4x8x8", 8, 4);
}

TEST_CASE("Cosmos DV8x16x16 layout: temporal down / up-sampling and attention inside a level", "[cosmos]") {
  const Imported m = import_cosmos("dv8x16x16", 16, 8);
  CHECK(m.info.config.resolution == 256);
  CHECK(m.info.config.encoder_blocks == 1);
  CHECK(m.tokenizer->grid() == std::vector<int64_t>{3, 4, 4});
  check_network("dv8x16x16", 16, 8);
}

TEST_CASE("Cosmos windows: 17 frames each, padded to 1 + 8k by repeating the ends", "[cosmos]") {
  // video_lib.py cuts windows of 17; pad_video_batch repeats frames_to_pad >> 1 first frames
  // and the rest of the last ones: 16 -> 17 (0 + 1), 20 -> 17 + (3 -> 9: 3 + 3), 5 -> 9 (2 + 2).
  const auto w16 = cosmos_windows(16);
  REQUIRE(w16.size() == 1);
  CHECK((w16[0].pad_front == 0 && w16[0].pad_back == 1));
  const auto w20 = cosmos_windows(20);
  REQUIRE(w20.size() == 2);
  CHECK((w20[0].start == 0 && w20[0].frames == 17 && w20[0].pad_front == 0 && w20[0].pad_back == 0));
  CHECK((w20[1].start == 17 && w20[1].frames == 3 && w20[1].pad_front == 3 && w20[1].pad_back == 3));
  const auto w5 = cosmos_windows(5);
  CHECK((w5[0].pad_front == 2 && w5[0].pad_back == 2));
  VideoTokenizerConfig c;
  c.network = "cosmos";
  CHECK(c.grid(VideoFormat{16, 8.0, 256, 256}) == std::vector<int64_t>{5, 32, 32});
  CHECK(c.grid(VideoFormat{20, 8.0, 256, 200}) == std::vector<int64_t>{5 + 3, 32, 26});  // 200 -> 208
}

TEST_CASE("A Cosmos tokenizer takes a long, odd-sized clip in windows and trains", "[cosmos]") {
  VideoTokenizerOptions o;
  o.channels = 1;  // depth: replicated to three channels
  o.frames = 20;
  o.height = 24;  // padded to 32 with black, cropped again
  o.width = 40;   // padded to 48
  o.config.network = "cosmos";
  o.config.input_channels = 3;
  o.config.channels = 4;
  o.config.channel_mult = {1, 2};
  o.config.encoder_blocks = 1;
  o.config.z_channels = 4;
  o.config.fsq_levels = {8, 5, 5, 5};
  torch::manual_seed(3);
  CosmosTokenizer tok(o);
  CHECK(tok.grid() == std::vector<int64_t>{8, 4, 6});
  const at::Tensor x = torch::rand({2, 20, 1, 24, 40}) * 2 - 1;
  const at::Tensor tokens = tok.encode(x, {});
  CHECK(tokens.sizes() == at::IntArrayRef({2, 8 * 4 * 6}));
  CHECK(tokens.max().item<int64_t>() < 1000);
  const at::Tensor y = tok.decode(tokens);
  CHECK(y.sizes() == x.sizes());
  // A window's tokens depend on that window's frames only.
  at::Tensor changed = x.clone();
  changed.narrow(1, 17, 3).fill_(0.5);
  const at::Tensor tokens2 = tok.encode(changed, {}).view({2, 8, 24});
  CHECK(at::equal(tokens2.narrow(1, 0, 5), tokens.view({2, 8, 24}).narrow(1, 0, 5)));
  CHECK_FALSE(at::equal(tokens2.narrow(1, 5, 3), tokens.view({2, 8, 24}).narrow(1, 5, 3)));
  tok.train();
  const TokenizerLoss l = tok.loss(x, {});
  l.total.backward();
  CHECK(std::isfinite(l.total.item<double>()));
  double grad = 0;
  for (const auto& p : tok.parameters()) grad += p.grad().defined() ? p.grad().abs().sum().item<double>() : 0;
  CHECK(grad > 0);
}

TEST_CASE("A cosmos config that is no Cosmos layout is refused naming the setting", "[cosmos]") {
  VideoTokenizerConfig c;
  c.network = "cosmos";
  c.spatial_compression = 64;  // 4 * 2^4 needs 5 levels; channel_mult has 3
  CHECK_THROWS_WITH(c.cosmos_layout(3).validate(), Catch::Contains("is not a Cosmos layout"));
}

TEST_CASE("Archives of a newer PyTorch's layout import to the same ids and video", "[cosmos]") {
  test::TempDir tmp;
  const std::string enc =
      test::repack_as_newer_torch(cosmos_fixture("dv4x8x8/encoder.jit"), (tmp / "encoder.jit").string());
  const std::string dec =
      test::repack_as_newer_torch(cosmos_fixture("dv4x8x8/decoder.jit"), (tmp / "decoder.jit").string());
  CHECK(read_script_archive(enc).version == "10");
  check_network("dv4x8x8", import_cosmos(enc, dec, 8, 4));
}

namespace {

ScriptArchive without(ScriptArchive a, const std::string& name) {
  a.tensors.erase(std::remove_if(a.tensors.begin(), a.tensors.end(), [&](const auto& t) { return t.first == name; }),
                  a.tensors.end());
  return a;
}

ScriptArchive with(ScriptArchive a, const std::string& name, const at::Tensor& value) {
  a = without(std::move(a), name);
  a.tensors.emplace_back(name, value);
  return a;
}

}  // namespace

TEST_CASE("Archives that are no Cosmos DV pair are refused naming the tensor", "[cosmos]") {
  const ScriptArchive enc = read_script_archive(cosmos_fixture("dv4x8x8/encoder.jit"));
  const ScriptArchive dec = read_script_archive(cosmos_fixture("dv4x8x8/decoder.jit"));
  const auto describe = [](const ScriptArchive& e, const ScriptArchive& d) {
    return describe_official_cosmos(e, d, 8, 4);
  };
  CHECK_NOTHROW(describe(enc, dec));
  CHECK_THROWS_WITH(describe(with(enc, "encoder.patcher3d.wavelets", at::ones({2})), dec),
                    Catch::Contains("only the Haar patcher"));
  CHECK_THROWS_WITH(describe(with(enc, "encoder.conv_in.0.conv3d.weight", at::zeros({8, 100, 1, 3, 3})), dec),
                    Catch::Contains("takes 100 channels, not a multiple of the 64 Haar bands"));
  CHECK_THROWS_WITH(describe(with(enc, "quantizer._levels", at::tensor({8, 8, 8, 5, 5}, at::kInt)), dec),
                    Catch::Contains("quant_conv gives 6 channels for 5 FSQ levels"));
  CHECK_THROWS_WITH(describe(without(enc, "quantizer._levels"), dec), Catch::Contains("no tensor quantizer._levels"));
  CHECK_THROWS_WITH(describe(enc, with(dec, "inv_quant.quantizer._levels", at::tensor({8, 8, 8, 5, 5, 4}, at::kInt))),
                    Catch::Contains("FSQ levels differ"));
  CHECK_THROWS_WITH(describe(enc, without(dec, "decoder.up.0.block.2.conv1.0.conv3d.weight")),
                    Catch::Contains("decoder levels have 2 blocks; a Cosmos decoder has the encoder's 2 + 1"));
  CHECK_THROWS_WITH(describe(enc, without(dec, "decoder.up.2.block.0.conv1.0.conv3d.weight")),
                    Catch::Contains("decoder levels differ"));
  // Attention in an encoder level the decoder does not mirror: no nominal resolution gives it.
  CHECK_THROWS_WITH(describe(with(enc, "encoder.down.0.attn.0.0.q.conv3d.weight", at::zeros({16, 16, 1, 1, 1})), dec),
                    Catch::Contains("is no Cosmos layout"));
  CHECK_THROWS_WITH(describe_official_cosmos(enc, dec, 64, 4), Catch::Contains("is not a Cosmos layout"));
}

TEST_CASE("Loading names the missing, unexpected and wrongly shaped tensors", "[cosmos]") {
  const ScriptArchive enc = read_script_archive(cosmos_fixture("dv4x8x8/encoder.jit"));
  const ScriptArchive dec = read_script_archive(cosmos_fixture("dv4x8x8/decoder.jit"));
  const OfficialCosmos info = describe_official_cosmos(enc, dec, 8, 4);
  VideoTokenizerOptions o;
  o.frames = 16;
  o.height = o.width = 64;
  o.config = info.config;
  CosmosTokenizer tok(o);
  const std::string norm = "encoder.mid.block_1.norm1.norm.weight";
  CHECK_THROWS_WITH(load_official_cosmos_state(tok, without(enc, norm), dec), Catch::Contains("missing keys: " + norm));
  CHECK_THROWS_WITH(load_official_cosmos_state(tok, with(enc, norm, at::ones({3})), dec),
                    Catch::Contains("wrong shapes: " + norm + " [3] (expected [32])"));
  CHECK_THROWS_WITH(load_official_cosmos_state(tok, enc, with(dec, "decoder.extra.weight", at::ones({3}))),
                    Catch::Contains("unexpected keys: decoder.extra.weight"));
}

TEST_CASE("A Cosmos tokenizer refuses inputs and settings it cannot take", "[cosmos]") {
  VideoTokenizerOptions o;
  o.frames = 16;
  o.height = o.width = 32;
  o.config.network = "cosmos";
  o.config.channels = 4;
  o.config.input_channels = 1;  // rgb (3 channels) shown as one
  CHECK_THROWS_WITH(CosmosTokenizer(o), Catch::Contains("input_channels 1 for a 3-channel modality"));
  o.config.input_channels = 0;
  CosmosTokenizer tok(o);
  CHECK_THROWS_WITH(tok.encode(torch::zeros({1, 16, 3, 32, 48}), {}),
                    Catch::Contains("expected [B, 16, 3, 32, 32] input"));
  CHECK_THROWS_WITH(tok.decode(torch::zeros({1, 7}, torch::kLong)), Catch::Contains("expected [B, 80] tokens"));
  VideoTokenizerConfig c;
  c.network = "cosmos";
  c.spatial_compression = 12;
  CHECK_THROWS_WITH(c.cosmos_layout(3).validate(), Catch::Contains("spatial_compression 12 is not a power of 2"));
}

TEST_CASE("Cosmos legacy_mode: the decoder's older choice of the levels that up-sample time", "[cosmos]") {
  // The official DecoderFactorized, with i_level_reverse = levels - 1 - level:
  //   legacy:  temporal_up = reverse < num_temporal_ups
  //   current: temporal_up = 0 < reverse < num_temporal_ups + 1
  //   spatial_up = temporal_up or (reverse < num_spatial_ups and num_spatial_ups > num_temporal_ups)
  // With patch 4, spatial 16 (2 spatial ups) and temporal 8 (1 temporal up) over 3 levels:
  //   level 2 (reverse 0): legacy {spatial, temporal}, current {spatial};
  //   level 1 (reverse 1): legacy {spatial}, current {spatial, temporal}.
  models::VideoTokenizerConfig c = models::VideoTokenizerConfig::for_profile(Profile::kTiny);
  c.network = "cosmos";
  c.channel_mult = {2, 4, 4};
  c.patch_size = 4;
  c.spatial_compression = 16;
  c.temporal_compression = 8;
  models::CosmosLayout current = c.cosmos_layout(3);
  c.legacy_mode = true;
  models::CosmosLayout legacy = c.cosmos_layout(3);
  CHECK(legacy.legacy_mode);
  using Up = std::pair<bool, bool>;
  CHECK(current.upsamples(2) == Up{true, false});
  CHECK(current.upsamples(1) == Up{true, true});
  CHECK(legacy.upsamples(2) == Up{true, true});
  CHECK(legacy.upsamples(1) == Up{true, false});
}
