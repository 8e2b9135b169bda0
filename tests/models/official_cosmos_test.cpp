// NVIDIA's Cosmos DV tokenizer read from TorchScript archives: fixtures of the official code
// (tests/fixtures/cosmos/make_fixtures.py: reduced-width DV4x8x8 and DV8x16x16 networks traced to
// encoder.jit / decoder.jit as the release ships them) give the official ids and decoded videos.
#include "models/official_cosmos.h"

#include <torch/torch.h>

#include "framework/error.h"
#include "framework/npy_file.h"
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

Imported import_cosmos(const std::string& dir, int64_t spatial, int64_t temporal, int64_t side = 64,
                       int64_t modality_channels = 3) {
  const ScriptArchive enc = read_script_archive(cosmos_fixture(dir + "/encoder.jit"));
  const ScriptArchive dec = read_script_archive(cosmos_fixture(dir + "/decoder.jit"));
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

// uint8 frames [T, H, W, 3] -> the rgb signal [1, T, 3, H, W] in [-1, 1].
at::Tensor rgb_signal(const at::Tensor& frames) {
  return frames.to(at::kFloat).div(127.5).sub(1.0).permute({0, 3, 1, 2}).unsqueeze(0);
}

void check_network(const std::string& name, int64_t spatial, int64_t temporal) {
  const Imported m = import_cosmos(name, spatial, temporal);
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
