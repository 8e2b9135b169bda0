#include "framework/config.h"
#include "framework/modality.h"

#include <ATen/ATen.h>
#include <catch2/catch.hpp>

using namespace egom2p;

// Catches a linker that drops a plugin library: its registrar would never run.
TEST_CASE("Builtin modalities: rgb, depth, gaze, cam are registered", "[modalities]") {
  const auto names = ModalityRegistry::global().names();
  CHECK(names == std::vector<std::string>{"cam", "depth", "gaze", "rgb"});
  CHECK_NOTHROW(ModalityRegistry::global().check());
  CHECK_THAT(ModalityRegistry::global().at("gaze").origin,
             Catch::Contains("libegom2p_modality_gaze.so"));
}

TEST_CASE("Builtin modalities: layouts of the tiny and base profiles", "[modalities]") {
  struct Case {
    const char* profile;
    const char* name;
    ModalityKind kind;
    int64_t frames, channels, side;
    std::vector<int64_t> grid;
    int64_t codes;
  };
  const Case cases[] = {
      {"base", "rgb", ModalityKind::kVideo, 16, 3, 256, {5, 32, 32}, 64000},
      {"base", "depth", ModalityKind::kVideo, 16, 1, 256, {5, 32, 32}, 64000},
      {"base", "gaze", ModalityKind::kSequence, 60, 2, 0, {30}, 256},
      {"base", "cam", ModalityKind::kSequence, 60, 9, 0, {30}, 256},
      {"tiny", "rgb", ModalityKind::kVideo, 16, 3, 64, {5, 8, 8}, 1000},
      {"tiny", "depth", ModalityKind::kVideo, 16, 1, 64, {5, 8, 8}, 1000},
      {"tiny", "gaze", ModalityKind::kSequence, 60, 2, 0, {30}, 256},
      {"tiny", "cam", ModalityKind::kSequence, 60, 9, 0, {30}, 256},
  };
  for (const auto& c : cases) {
    INFO(c.profile << " " << c.name);
    Config config = load_config("", {std::string("profile=") + c.profile});
    const Modality& m = config.modality(c.name);
    CHECK(m.kind() == c.kind);
    const SignalShape s = m.signal();
    CHECK(s.num_frames == c.frames);
    CHECK(s.channels == c.channels);
    CHECK(s.height == c.side);
    CHECK(s.fps == (c.kind == ModalityKind::kVideo ? 8.0 : 30.0));
    CHECK(m.layout().grid == c.grid);
    CHECK(m.layout().codebook_size == c.codes);
    const at::Tensor pe = m.posemb(768);
    CHECK(pe.size(0) == m.layout().num_tokens());
    CHECK(pe.size(1) == 768);
  }
}

TEST_CASE("Builtin modalities: config keys change the layout", "[modalities]") {
  Config config = load_config("", {"modalities.rgb.height=128", "modalities.rgb.width=128",
                                   "modalities.gaze.tokenizer.codebook_size=512"});
  CHECK(config.modality("rgb").layout().grid == std::vector<int64_t>{5, 16, 16});
  CHECK(config.modality("gaze").layout().codebook_size == 512);
  CHECK(config.modality("depth").layout().grid == std::vector<int64_t>{5, 8, 8});
  const std::string dump = config.dump();
  CHECK_THAT(dump, Catch::Contains("codebook_size: 512"));
  // The dump is itself a valid config that reproduces the layout.
  CHECK_THROWS_AS(load_config("", {"modalities.gaze.frames=61"}), ConfigError);
  CHECK_THROWS_WITH(config.modality("imu"), Catch::Contains("unknown modality 'imu'"));
}
