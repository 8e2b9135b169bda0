#include "models/tokenizer_configs.h"
#include "framework/config/config_node.h"
#include "framework/config/config_reader.h"

#include <catch2/catch.hpp>

using namespace egom2p;
using namespace egom2p::models;

TEST_CASE("VideoTokenizerConfig: latent grid of the DV 4x8x8 tokenizer", "[models][tokenizer_configs]") {
  struct Case {
    int64_t frames, height, width;
    std::vector<int64_t> grid;
  };
  const Case cases[] = {
      {16, 256, 256, {5, 32, 32}},                               // the paper: 5120 tokens
      {17, 256, 256, {5, 32, 32}},                               // 1 + ceil(16/4)
      {16, 64, 64, {5, 8, 8}},                                   // tiny: 320 tokens
      {1, 64, 64, {1, 8, 8}},      {16, 120, 200, {5, 16, 26}},  // padded to 128 x 208
  };
  const VideoTokenizerConfig c = VideoTokenizerConfig::for_profile(Profile::kBase);
  for (const auto& k : cases) {
    VideoFormat f;
    f.num_frames = k.frames;
    f.height = k.height;
    f.width = k.width;
    CHECK(c.grid(f) == k.grid);
  }
  CHECK(c.codebook_size() == 64000);
  CHECK(VideoTokenizerConfig::for_profile(Profile::kTiny).codebook_size() == 1000);
}

TEST_CASE("VideoTokenizerConfig: a codebook beyond uint16 tokens is rejected", "[models][tokenizer_configs]") {
  VideoTokenizerConfig c;
  const ConfigNode doc = parse_config_text("fsq_levels: [8, 8, 8, 8, 8, 8]\n", "v.yaml");
  try {
    ConfigReader::read(doc, c);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("v.yaml:1:13: fsq_levels: codebook of 262144 codes"));
  }
}

TEST_CASE("VideoTokenizerConfig: half a TorchScript pair and impossible compressions are rejected",
          "[models][tokenizer_configs]") {
  auto error_of = [](const std::string& text) {
    VideoTokenizerConfig c;
    try {
      ConfigReader::read(parse_config_text(text, "v.yaml"), c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK_THAT(error_of("torchscript_encoder: enc.jit\n"),
             Catch::Contains("torchscript_decoder: set both torchscript_encoder and torchscript_decoder, or neither"));
  CHECK_THAT(error_of("temporal_compression: 3\n"),
             Catch::Contains("temporal_compression: 3 is not a power of two >= 2"));
  CHECK_THAT(error_of("spatial_compression: 64\n"), Catch::Contains("spatial_compression: 64 must be the patch size"));
  CHECK(error_of("torchscript_encoder: e.jit\ntorchscript_decoder: d.jit\n") == "(no error)");
  CHECK_THAT(error_of("network: mlp\n"), Catch::Contains("network"));
  CHECK_THAT(error_of("network: mlp\n"), Catch::Contains("cells"));
  CHECK(error_of("network: cells\ncell_hidden: 64\n") == "(no error)");
}

TEST_CASE("SequenceTokenizerConfig: 60 samples -> 30 tokens", "[models][tokenizer_configs]") {
  SequenceTokenizerConfig c = SequenceTokenizerConfig::for_profile(Profile::kBase);
  StreamFormat f;
  CHECK(c.grid(f) == std::vector<int64_t>{30});
  CHECK(c.dim == 768);
  CHECK(c.num_layers == 12);
  c.patch_size = 4;
  CHECK(c.grid(f) == std::vector<int64_t>{15});
  SequenceTokenizerConfig bad;
  CHECK_THROWS_AS(ConfigReader::read(parse_config_text("dim: 100\nnum_heads: 12\n", "s.yaml"), bad), ConfigError);
}
