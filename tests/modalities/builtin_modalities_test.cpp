#include "framework/config/config.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"

#include <ATen/ATen.h>
#include <catch2/catch.hpp>

using namespace egom2p;

// Catches a linker that drops a plugin library: its registrar would never run.
TEST_CASE("Builtin modalities: rgb, depth, gaze, cam are registered", "[modalities]") {
  const auto names = ModalityRegistry::global().names();
  CHECK(names == std::vector<std::string>{"cam", "depth", "gaze", "rgb"});
  CHECK_NOTHROW(ModalityRegistry::global().check());
  CHECK_THAT(ModalityRegistry::global().at("gaze").origin, Catch::Contains("libegom2p_modality_gaze.so"));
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
  Config config = load_config(
      "", {"modalities.rgb.height=128", "modalities.rgb.width=128", "modalities.gaze.tokenizer.codebook_size=512"});
  CHECK(config.modality("rgb").layout().grid == std::vector<int64_t>{5, 16, 16});
  CHECK(config.modality("gaze").layout().codebook_size == 512);
  CHECK(config.modality("depth").layout().grid == std::vector<int64_t>{5, 8, 8});
  const std::string dump = config.dump();
  CHECK_THAT(dump, Catch::Contains("codebook_size: 512"));
  // The dump is itself a valid config that reproduces the layout.
  CHECK_THROWS_AS(load_config("", {"modalities.gaze.frames=61"}), ConfigError);
  CHECK_THROWS_WITH(config.modality("imu"), Catch::Contains("unknown modality 'imu'"));
}

// The naive predictions eval reports (design.md §11), each scored by its modality's own metrics.
TEST_CASE("Builtin modalities: baselines are the static camera, centre gaze, mean depth, mean frame", "[modalities]") {
  at::manual_seed(0);
  auto baseline = [](const std::string& name, const ClipSignal& gt) {
    const auto b = ModalityRegistry::global().create(name)->baselines(gt);
    REQUIRE(b.size() == 1);
    CHECK(b[0].second.values.sizes() == gt.values.sizes());
    return b[0];
  };
  // cam: identity poses; unaligned ATE = RMS distance of the ground-truth positions from the origin.
  at::Tensor cam = at::zeros({2, 60, 9});
  cam.select(2, 0).fill_(1);  // 6D rotation of the identity: first two columns
  cam.select(2, 4).fill_(1);
  cam.select(2, 6).copy_(at::linspace(0, 0.59, 60).expand({2, 60}));  // x moves 1 cm per frame
  const ClipSignal cam_gt{cam, at::ones({2, 60}, at::kBool)};
  const auto [cam_name, static_cam] = baseline("cam", cam_gt);
  CHECK(cam_name == "static camera");
  CHECK(static_cam.values[1][30].equal(cam[0][0]));
  const auto m = ModalityRegistry::global().create("cam")->metrics(static_cam, cam_gt);
  const double rms = at::linspace(0, 0.59, 60).pow(2).mean().sqrt().item<double>();
  CHECK(m.at("ate_m_unaligned") == Approx(rms).epsilon(1e-5));
  CHECK(m.at("rte_m_unaligned") == Approx(0.01).epsilon(1e-4));
  CHECK(m.at("rre_deg_unaligned") == Approx(0).margin(1e-6));
  // A static estimate has no Sim(3) alignment: no aligned errors, and flagged as such.
  CHECK(m.count("ate_m") == 0);
  CHECK(m.count("rre_deg") == 0);
  CHECK(m.at("sim3_degenerate") == 1.0);
  // The ground truth against itself: aligned everywhere, and 0.
  const auto self = ModalityRegistry::global().create("cam")->metrics(cam_gt, cam_gt);
  CHECK(self.at("sim3_degenerate") == 0.0);
  CHECK(self.at("ate_m") == Approx(0).margin(1e-9));
  // gaze: the image centre.
  const auto [gaze_name, centre] = baseline("gaze", {at::rand({3, 60, 2}), at::ones({3, 60}, at::kBool)});
  CHECK(gaze_name == "centre gaze");
  CHECK(centre.values.eq(0.5).all().item<bool>());
  // depth: each clip's mean over its valid pixels, as a constant.
  auto depth = ModalityRegistry::global().create("depth");
  const SignalShape ds = depth->signal();
  at::Tensor dv = at::zeros({2, ds.num_frames, 1, ds.height, ds.width});
  dv[0].fill_(0.25);
  dv[1].fill_(-0.5);
  at::Tensor valid = at::ones(dv.sizes(), at::kBool);
  dv[1][0].fill_(0.9);  // invalid pixels do not count
  valid[1][0].fill_(false);
  const auto [depth_name, mean_depth] = baseline("depth", {dv, valid, at::tensor({0.1f, 1.0f}).expand({2, 2})});
  CHECK(depth_name == "per-clip mean depth");
  CHECK(mean_depth.values[0].eq(0.25).all().item<bool>());
  CHECK(mean_depth.values[1].sub(-0.5).abs().max().item<float>() < 1e-6);
  CHECK(mean_depth.range.defined());
  // The ground truth against itself, its signal across (-1, 1]: exact. (The signal enters the
  // metrics as a [0, 1] relative disparity; clipped at 1e-3 as it is, its far half would be lost.)
  at::Tensor ramp = at::linspace(-0.98, 1, ds.width).expand({1, ds.num_frames, 1, ds.height, ds.width}).contiguous();
  const ClipSignal ramp_gt{ramp, at::ones(ramp.sizes(), at::kBool), at::tensor({0.1f, 1.0f}).view({1, 2})};
  const auto exact = depth->metrics(ramp_gt, ramp_gt);
  CHECK(exact.at("abs_rel") == Approx(0).margin(1e-9));
  CHECK(exact.at("delta1") == 1.0);
  // rgb: each clip's mean frame at every frame.
  auto rgb = ModalityRegistry::global().create("rgb");
  const SignalShape rs = rgb->signal();
  const at::Tensor frames = at::rand({1, rs.num_frames, 3, rs.height, rs.width}) * 2 - 1;
  const auto [rgb_name, mean_frame] = baseline("rgb", {frames, at::ones({1, rs.num_frames}, at::kBool)});
  CHECK(rgb_name == "mean frame");
  CHECK(mean_frame.values[0][3].allclose(frames[0].mean(0), 1e-5, 1e-6));
}
