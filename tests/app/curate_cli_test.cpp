// `egom2p curate` and `egom2p bench curate` as a user runs them: exit codes, summary, resume.
#include "data/video_io.h"
#include "framework/io/npy_file.h"
#include "tests/data/recording_fixture.h"
#include "tests/test_support.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <functional>
#include <regex>
#include <sstream>

using Catch::Matchers::Contains;
using egom2p::test::egom2p_cli;
using egom2p::test::run_command;
namespace fs = std::filesystem;

namespace {
const std::string kConfig = std::string(EGOM2P_SOURCE_DIR) + "/configs/curate/generic.yaml";
}  // namespace

TEST_CASE("CLI: egom2p curate writes clips and a summary, resumes, reports failures", "[app][cli][curate]") {
  egom2p::test::TempDir dir;
  egom2p::test::FixtureRecording fixture;
  fixture.seconds = 4.5;
  fixture.write(dir / "in" / "walk_a");
  fixture.write(dir / "in" / "walk_b");
  const std::string args =
      fmt::format("curate --config {} --set curate.input={} --set out={} --set curate.val_fraction=0 -q", kConfig,
                  (dir / "in").string(), (dir / "clips").string());
  auto r = egom2p_cli(args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("generic: 2 recordings, 0 failed; 4 clips written"));
  CHECK(fs::exists(dir / "clips" / "generic" / "train" / "walk_b_000001" / "rgb.mp4"));
  CHECK(fs::exists(dir / "clips" / "generic" / "curate_summary.yaml"));

  r = egom2p_cli(args);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("0 clips written, 4 already complete"));

  // A recording too short for a clip: reported, skipped, exit 1; --fail-fast too.
  fixture.seconds = 1.0;
  fixture.write(dir / "in" / "walk_c");
  r = egom2p_cli(args);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output,
             Contains("skipped walk_c") && Contains("shorter than one clip") && Contains("1 of 3 recordings failed"));
  CHECK_THAT(egom2p::test::read_text(dir / "clips" / "generic" / "curate_summary.yaml"),
             Contains("recordings_failed: 1"));
  r = egom2p_cli(args + " --fail-fast --set curate.workers=1");
  CHECK(r.exit_code == 1);

  // A config mistake is exit 2 with its key.
  r = egom2p_cli(args + " --set curate.strid_s=1");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("strid_s") && Contains("stride_s"));
  r = egom2p_cli(fmt::format("curate --config {} --set curate.adapter=nope --set curate.input={} --set out={}", kConfig,
                             (dir / "in").string(), (dir / "x").string()));
  CHECK(r.exit_code != 0);
  CHECK_THAT(r.output, Contains("nope") && Contains("generic"));
}

TEST_CASE("CLI: bench curate prints egom2p and ffmpeg frames/s and their ratio", "[app][cli][curate]") {
  auto r = egom2p_cli("bench curate --modality rgb --seconds 2 --preset ultrafast");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("egom2p") && Contains("source frames/s"));
  // ffmpeg is a declared dependency (scripts/setup.sh), so the ratio is there.
  CHECK_THAT(r.output, Contains("ratio egom2p / ffmpeg ="));
  // Another video modality has no crf / preset to give both sides: refused, naming the key.
  r = egom2p_cli("bench curate --modality depth --seconds 2");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("modalities.depth.crf"));
}

TEST_CASE("CLI: egom2p synth writes generic recordings that egom2p curate turns into clips", "[app][cli][synth]") {
  egom2p::test::TempDir dir;
  const std::string synth_config = std::string(EGOM2P_SOURCE_DIR) + "/configs/synth/default.yaml";
  const std::string small =
      " --set synth.full.recordings=1 --set synth.full.seconds=4.5 --set synth.nogaze.recordings=1"
      " --set synth.nogaze.seconds=2.5 --set synth.nodepth.recordings=0 --set synth.noisy.recordings=0";
  auto r = egom2p_cli("synth --config " + synth_config + " --out " + (dir / "synth").string() + small);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("2 recordings written"));
  for (const char* f : {"recording.yaml", "video.mp4", "depth.mkv", "trajectory.csv", "gaze.csv"})
    CHECK(fs::exists(dir / "synth" / "synth_full" / "rec0000" / f));
  CHECK_FALSE(fs::exists(dir / "synth" / "synth_nogaze" / "rec0000" / "gaze.csv"));
  r = egom2p_cli("synth --config " + synth_config + " --out " + (dir / "synth").string() + small);
  CHECK_THAT(r.output, Contains("0 recordings written, 2 already complete"));

  const std::string curate_config = std::string(EGOM2P_SOURCE_DIR) + "/configs/curate/synth.yaml";
  r = egom2p_cli("curate --config " + curate_config + " --set curate.input=" + (dir / "synth").string() +
                 " --set out=" + (dir / "clips").string() + " --set curate.val_fraction=0");
  REQUIRE(r.exit_code == 0);
  // configs/curate/synth.yaml starts a clip every 0.5 s.
  CHECK_THAT(r.output, Contains("synth_full: 1 recordings, 0 failed; 6 clips written") &&
                           Contains("synth_nogaze: 1 recordings, 0 failed; 2 clips written"));

  r = egom2p_cli("synth --config " + synth_config + " --out " + (dir / "x").string() + " --set synth.widht=64");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("widht") && Contains("width"));
  r = egom2p_cli("synth --config " + synth_config + " --preview " + (dir / "preview").string());
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir / "preview" / "synth_frame_1.png"));
}

TEST_CASE("CLI: metrics cam prints evo-style APE / RPE summaries of two TUM files", "[app][cli][metrics]") {
  const std::string gt = egom2p::test::realdata("trajectories/tum_fr1_xyz_groundtruth.txt");
  const std::string est = egom2p::test::realdata("trajectories/tum_fr1_xyz_rgbdslam_estimate.txt");
  if (gt.empty() || est.empty()) return;
  auto r = egom2p_cli("metrics cam --gt " + gt + " --est " + est);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("785 of 788 estimated poses matched") && Contains("APE w.r.t. translation part (m)") &&
                           Contains("RPE w.r.t. rotation angle (deg)") && Contains("rmse"));
  r = egom2p_cli("metrics cam --gt " + gt + " --est " + est + " --align none --max-dt 0.02");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("alignment none"));
  r = egom2p_cli("metrics cam --gt " + gt + " --est " + est + " --align sim4");
  CHECK(r.exit_code == 2);
  r = egom2p_cli("metrics cam --gt " + gt + " --est " + est + " --format bag");
  CHECK(r.exit_code == 2);
  // evo_ape kitti --align: its published KITTI 00 ORB-SLAM result, rmse 1.303450 m.
  const std::string kitti_gt = egom2p::test::realdata("trajectories/kitti_00_groundtruth_poses.txt");
  const std::string kitti_est = egom2p::test::realdata("trajectories/kitti_00_orbslam_stereo_estimate.txt");
  r = egom2p_cli("metrics cam --format kitti --align se3 --gt " + kitti_gt + " --est " + kitti_est);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("4541 poses paired by line") && Contains("metrics cam: ATE 1.303450 m"));
  egom2p::test::TempDir dir;
  egom2p::test::write_text(dir / "far.txt", "100 0 0 0 0 0 0 1\n101 0 0 0 0 0 0 1\n102 0 0 0 0 0 0 1\n");
  r = egom2p_cli("metrics cam --gt " + gt + " --est " + (dir / "far.txt").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("only 0 poses match"));
}

TEST_CASE("CLI: metrics depth on .npy / .npz arrays prints the clips' summary line", "[app][cli][metrics]") {
  egom2p::test::TempDir dir;
  // The hand case of the depth-array metrics test: AbsRel (0.125 + 0.12 + 1 / 43) / 3.
  const auto gt = (dir / "gt.npz").string(), pred = (dir / "pred.npy").string();
  egom2p::write_npz(gt, {{"disparity", at::tensor({1.0, 0.5, 1.0 / 3, 0.0}, at::kDouble).view({1, 1, 2, 2})}});
  egom2p::write_npy(pred, at::tensor({1.0f, 2.0f, 4.0f, 9.0f}).view({1, 2, 2}));
  auto r = egom2p_cli("metrics depth --gt " + gt + " --pred " + pred + " --max-depth 10");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("1 frame(s)") && Contains("mean over frames:  abs_rel 0.0894186  delta1 1"));
  r = egom2p_cli("metrics depth --gt " + gt + " --pred " + pred);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--max-depth"));
  r = egom2p_cli("metrics depth --gt " + gt + " --pred " + pred + " --max-depth 10 --pred-space inverse");
  CHECK(r.exit_code == 2);
  r = egom2p_cli("metrics depth --gt " + gt + " --pred " + (dir / "missing.npy").string() + " --max-depth 10");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("missing.npy"));
  r = egom2p_cli("metrics depth --gt " + dir.path().string() + " --pred " + dir.path().string() + " --max-depth 10");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("for .npy / .npz arrays"));
}

TEST_CASE("CLI: bench tokenizer prints encode and decode clips/s", "[app][cli][tokenizer]") {
  auto r = egom2p_cli("bench tokenizer --modality gaze --batch 8 --repeats 1");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("encode") && Contains("clips/s"));
  r = egom2p_cli("bench tokenizer --modality rgb --repeats 1 --set modalities.rgb.tokenizer.channels=8");
  CHECK(r.exit_code == 0);
  // Video: fp32 and bf16 with the same weights, and bf16 against fp32.
  CHECK_THAT(r.output, Contains("random clips of 16x64x64") && Contains("fp32: encode") && Contains("bf16: encode") &&
                           Contains("peak resident") && Contains("of the tokens equal"));
  r = egom2p_cli(
      "bench tokenizer --modality rgb --repeats 1 --precision fp32 --set modalities.rgb.tokenizer.channels=8");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, !Contains("bf16: encode"));
  CHECK(egom2p_cli("bench tokenizer --modality imu").exit_code == 2);
}
