// `egom2p curate` and `egom2p bench curate` as a user runs them: exit codes, summary, resume.
#include "data/video_io.h"
#include "tests/data/recording_fixture.h"
#include "tests/test_support.h"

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
  auto r = egom2p_cli("bench curate --seconds 2 --preset ultrafast");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("egom2p") && Contains("source frames/s"));
  // ffmpeg is a declared dependency (scripts/setup.sh), so the ratio is there.
  CHECK_THAT(r.output, Contains("ratio egom2p / ffmpeg ="));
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
  egom2p::test::TempDir dir;
  egom2p::test::write_text(dir / "far.txt", "100 0 0 0 0 0 0 1\n101 0 0 0 0 0 0 1\n102 0 0 0 0 0 0 1\n");
  r = egom2p_cli("metrics cam --gt " + gt + " --est " + (dir / "far.txt").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("only 0 poses match"));
}

TEST_CASE("CLI: tokenizer train and eval on synthetic clips, --resume continues", "[app][cli][tokenizer]") {
  egom2p::test::TempDir dir;
  const std::string root = EGOM2P_SOURCE_DIR;
  const std::string synth =
      " --set synth.full.recordings=2 --set synth.full.seconds=6.5 --set synth.nogaze.recordings=0"
      " --set synth.nodepth.recordings=0 --set synth.noisy.recordings=0";
  REQUIRE(egom2p_cli("synth --config " + root + "/configs/synth/default.yaml --out " + (dir / "synth").string() + synth)
              .exit_code == 0);
  REQUIRE(egom2p_cli("curate --config " + root + "/configs/curate/synth.yaml --set curate.input=" +
                     (dir / "synth").string() + " --set out=" + (dir / "clips").string() +
                     " --set curate.val_recordings=[rec0001] --set curate.val_fraction=0"
                     " --set curate.stride_s=2")
              .exit_code == 0);
  const std::string args =
      "--config " + root + "/configs/tokenizers/gaze_tiny.yaml --set tokenizer.clips=" + (dir / "clips").string() +
      " --set out=" + (dir / "tok").string() +
      " --set train.steps=12 --set train.checkpoint_every=6 --set train.val_every=0 --set train.log_every=3";
  auto r = egom2p_cli("tokenizer train " + args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("gaze on 3 clips (3 val)") && Contains("12 steps") && Contains("mse"));
  CHECK(fs::exists(dir / "tok" / "tokenizer.pt"));
  CHECK_THAT(egom2p::test::read_text(dir / "tok" / "train_log.csv"),
             Contains("codes_replaced") && Contains("perplexity"));
  r = egom2p_cli("tokenizer train " + args + " --set train.steps=15 --resume");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("resumed at step 12") && Contains("15 steps"));
  r = egom2p_cli("tokenizer eval " + args);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("tokenizer eval: gaze on 3 clips of 'val'") && Contains("codes_used"));
  r = egom2p_cli("tokenizer train " + args + " --set modalities.gaze.tokenizer.codebook_updates_until=1.5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("modalities.gaze.tokenizer.codebook_updates_until: must be <= 1, got 1.5"));
  r = egom2p_cli("tokenizer eval " + args + " --max-clips 2");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("tokenizer eval: gaze on 2 clips of 'val'"));
  // --write: the reconstructions as the modality's files, one folder per clip (the first clips).
  r = egom2p_cli("tokenizer eval " + args + " --write " + (dir / "rec_gaze").string() + " --write-clips 2");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("wrote 2 reconstructions under"));
  int64_t gaze_folders = 0;
  for (const auto& e : fs::directory_iterator(dir / "rec_gaze" / "synth_full" / "val")) {
    ++gaze_folders;
    const std::string csv = egom2p::test::read_text(e.path() / "gaze.csv");
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 61);   // the header and 60 samples
    CHECK_FALSE(fs::exists(e.path() / "side_by_side.mp4"));  // a stream has no frames to put side by side
  }
  CHECK(gaze_folders == 2);
  // A folder that cannot be made (under a file): the path and the reason, not an internal error.
  egom2p::test::write_text(dir / "a_file", "x");
  r = egom2p_cli("tokenizer eval " + args + " --write " + (dir / "a_file" / "rec").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("cannot create directories") && Contains((dir / "a_file" / "rec").string()) &&
                           !Contains("internal"));
  r = egom2p_cli("tokenizer eval " + args + " --write " + (dir / "rec_gaze").string() + " --write-clips 0");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--write-clips: must be > 0, got 0"));
  for (const auto& [value, error] : std::vector<std::pair<std::string, std::string>>{
           {"0", "--max-clips: must be > 0, got 0"}, {"two", "--max-clips: expected a number > 0, got 'two'"}}) {
    r = egom2p_cli("tokenizer eval " + args + " --max-clips " + value);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(error));
  }
  // Weights of another tokenizer, and no weights at all, are refused with the file named.
  r = egom2p_cli("tokenizer eval " + args + " --set tokenizer.modality=cam");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output,
             Contains("tokenizer.pt: not weights of this model / config: 'norm_mean' is [2] in the file, [9] here"));
  r = egom2p_cli("tokenizer eval " + args + " --checkpoint " + (dir / "none.pt").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("none.pt: no tokenizer weights"));

  // The video tokenizer on the same clips (a narrow network, a few steps), then on real footage.
  const std::string rgb = "--config " + root +
                          "/configs/tokenizers/rgb_tiny.yaml --set tokenizer.clips=" + (dir / "clips").string() +
                          " --set out=" + (dir / "rgb").string() +
                          " --set modalities.rgb.tokenizer.channels=8 --set train.steps=2 --set train.batch_size=2"
                          " --set train.val_every=0 --set train.checkpoint_every=2";
  r = egom2p_cli("tokenizer train " + rgb);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output,
             Contains("rgb on 3 clips (3 val), 5x8x8 tokens x 1000 codes") && Contains("psnr") && Contains("ssim"));
  REQUIRE_THAT(egom2p::test::read_text(dir / "rgb" / "config.yaml"),
               Contains("train_precision: \"bf16\""));  // rgb_tiny's
  for (const auto& [set, error] : std::vector<std::pair<std::string, std::string>>{
           {"tokenizer.train_precision=fp16", "tokenizer.train_precision: must be one of fp32, bf16, got 'fp16'"},
           {"modalities.rgb.tokenizer.encode_precision=half",
            "modalities.rgb.tokenizer.encode_precision: must be one of fp32, bf16, got 'half'"}}) {
    r = egom2p_cli("tokenizer train " + rgb + " --set " + set);
    INFO(set << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(error));
  }
  r = egom2p_cli("tokenizer eval " + rgb + " --write " + (dir / "rec_rgb").string());
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("wrote 3 reconstructions under"));  // all 3, fewer than --write-clips' 4
  for (const auto& e : fs::directory_iterator(dir / "rec_rgb" / "synth_full" / "val")) {
    const std::string both = (e.path() / "side_by_side.mp4").string();
    CHECK(egom2p::data::read_frame_times(both).size() == 16);
    const egom2p::data::VideoReader reader(both, egom2p::data::PixelLayout::kNone);
    CHECK(reader.info().width == 2 * 64);  // input | reconstruction
    CHECK(reader.info().height == 64);
    CHECK(egom2p::data::read_frame_times((e.path() / "rgb.mp4").string()).size() == 16);
  }
  // Real footage (the shared real-data folder, README): without the real-data folder these parts are skipped (realdata
  // warns, or fails under CI=true), the synthetic ones still run.
  const std::string video = egom2p::test::realdata("video/adl_P11_16frames_mjpeg.avi");
  const std::string colour = egom2p::test::realdata("rgbd/open3d_single_pairs/TUM_color.png");
  const std::string depth_png = egom2p::test::realdata("rgbd/open3d_single_pairs/TUM_depth.png");
  const bool footage = !video.empty() && !colour.empty() && !depth_png.empty();
  if (footage) {
    r = egom2p_cli("tokenizer eval " + rgb + " --footage " + video + " --footage " + colour + " --write " +
                   (dir / "rec_footage").string());
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("adl_P11_16frames_mjpeg.avi: codes_used") && Contains("TUM_color.png: codes_used") &&
                             Contains("psnr"));
    for (const char* name : {"adl_P11_16frames_mjpeg", "TUM_color"})  // a folder per footage, named by its file
      CHECK(fs::exists(dir / "rec_footage" / name / "side_by_side.mp4"));
    // Two footage of one name would write one folder: refused before anything is read or written.
    fs::create_directories(dir / "copy");
    fs::copy_file(colour, dir / "copy" / "TUM_color.png");
    r = egom2p_cli("tokenizer eval " + rgb + " --footage " + colour + " --footage " +
                   (dir / "copy" / "TUM_color.png").string() + " --write " + (dir / "rec_same").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("would both be written to " + (dir / "rec_same" / "TUM_color").string()) &&
                             Contains("expected files of different names"));
    CHECK_FALSE(fs::exists(dir / "rec_same"));
  }
  const std::string depth = "--config " + root +
                            "/configs/tokenizers/depth_tiny.yaml --set tokenizer.clips=" + (dir / "clips").string() +
                            " --set out=" + (dir / "depth").string() +
                            " --set modalities.depth.tokenizer.channels=8 --set train.steps=2 --set train.batch_size=2"
                            " --set train.val_every=0";
  r = egom2p_cli("tokenizer train " + depth);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("abs_rel") && Contains("delta1"));
  if (footage) {
    r = egom2p_cli("tokenizer eval " + depth + " --depth-scale 5000 --footage " + depth_png);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("TUM_depth.png: abs_rel"));
    r = egom2p_cli("tokenizer eval " + depth + " --footage " + colour);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Contains("TUM_color.png: depth PNG must be 16-bit"));
  }
  fs::create_directories(dir / "no_images");
  r = egom2p_cli("tokenizer eval " + rgb + " --footage " + (dir / "no_images").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("no_images: no images (.png, .jpg, .pgm, .ppm) in the folder"));
  r = egom2p_cli("tokenizer eval " + args + " --footage " + (dir / "no_images").string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("no_images: gaze footage is an .npy of [60, 2] points"));

  // The three tokenizers' run folders -> a token database; --info, --verify; a rerun resumes.
  const std::string db = (dir / "tokens").string();
  const std::string tokenize = "tokenize --config " + root +
                               "/configs/tokenize/synth.yaml --set tokenize.clips=" + (dir / "clips").string() +
                               " --set out=" + db + " --set tokenize.tokenizers=[" + (dir / "rgb").string() + "," +
                               (dir / "depth").string() + "," + (dir / "tok").string() + "]";
  r = egom2p_cli(tokenize);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("tokenize: 6 clips") && Contains("2 chunks written, 0 already complete") &&
                           Contains("rgb 1920, depth 1920, gaze 180"));
  r = egom2p_cli("tokenize --info " + db);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("complete") && Contains("5x8x8") && Contains("synth_full") && Contains("yes") &&
                           Contains("4020"));
  r = egom2p_cli("tokenize --verify " + db);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("OK: 2 index files, 6 shards"));
  r = egom2p_cli(tokenize);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("0 chunks written, 2 already complete"));
  // A tokenizer's identity is the settings that differ from the defaults: its config.yaml without
  // the docs (or without a key at its default) is the same tokenizer; encoding in another
  // precision is not.
  const fs::path rgb_config = dir / "rgb" / "config.yaml";
  const std::string rgb_yaml = egom2p::test::read_text(rgb_config);
  REQUIRE_THAT(rgb_yaml, Contains("encode_precision: \"bf16\""));
  egom2p::test::write_text(rgb_config, std::regex_replace(rgb_yaml, std::regex("  # .*"), ""));
  r = egom2p_cli(tokenize);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("0 chunks written, 2 already complete"));
  egom2p::test::write_text(
      rgb_config, std::regex_replace(rgb_yaml, std::regex("encode_precision: \"bf16\""), "encode_precision: \"fp32\""));
  r = egom2p_cli(tokenize);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains(db + "/manifest.yaml: the database was made with other tokenizers: modality 0"));
  egom2p::test::write_text(rgb_config, rgb_yaml);
  // Retrained gaze weights are another tokenizer: the database is not silently mixed.
  REQUIRE(egom2p_cli("tokenizer train " + args + " --set train.steps=16 --resume").exit_code == 0);
  r = egom2p_cli(tokenize);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains(db + "/manifest.yaml: the database was made with other tokenizers: modality 2"));
  // Configuration mistakes, each before anything is written.
  const std::string tokenize_cfg = "tokenize --config " + root +
                                   "/configs/tokenize/synth.yaml --set tokenize.clips=" + (dir / "clips").string() +
                                   " --set out=" + (dir / "tokens2").string();
  r = egom2p_cli(tokenize_cfg + " --set tokenize.tokenizers=[" + (dir / "rgb").string() + "," + (dir / "rgb").string() +
                 "]");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("tokenize.tokenizers: two tokenizers for 'rgb'"));
  r = egom2p_cli(tokenize_cfg + " --set tokenize.tokenizers=[]");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("tokenize.tokenizers: empty"));
  r = egom2p_cli(tokenize_cfg + " --set tokenize.tokenizers=[" + (dir / "rgb").string() +
                 "] --set tokenize.datasets=[nope]");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("no dataset 'nope' (it has: synth_full)"));
  r = egom2p_cli("tokenize --info " + (dir / "nowhere").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("nowhere/manifest.yaml: missing (not a token database"));

  // Pretraining on that database (a small model, a few steps): logs, TensorBoard, weights.
  const std::string pt = (dir / "pt").string();
  const std::string train = "train --config " + root + "/configs/pretrain/tiny.yaml --set pretrain.tokens=" + db +
                            " --set model.dim=48 --set model.encoder_layers=1 --set model.decoder_layers=1"
                            " --set sampler.input_budget=32 --set sampler.target_budget=32 --set train.batch_size=4"
                            " --set train.log_every=1 --set train.val_every=0 --set pretrain.val_batches=2"
                            " --set train.checkpoint_every=2 --set train.warmup_steps=1";
  r = egom2p_cli(train + " --set out=" + pt + " --set train.steps=4");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("parameters (") && Contains("with tied heads)") && Contains("(unigram ") &&
                           Contains("4 steps (4 this run) in") && Contains(" tok/s"));
  // Validation over two batches gives each modality's mean and its standard error over them.
  CHECK(std::regex_search(r.output, std::regex(R"(train: step 4: val \w+ \d+\.\d{4} \+- \d+\.\d{3} \(unigram )")));
  CHECK(fs::exists(dir / "pt" / "model.pt"));
  CHECK_THAT(egom2p::test::read_text(dir / "pt" / "train_log.csv"), Contains("loss_rgb") && Contains("loss_gaze"));
  CHECK_FALSE(fs::is_empty(dir / "pt" / "tensorboard"));
  // model.loss_weights: a malformed entry is refused when the config is read, an unknown name
  // when the model knows its modalities; neither trains.
  for (const auto& [set, error] : std::vector<std::pair<std::string, std::string>>{
           {"'model.loss_weights=[gaze=-1]'",
            "model.loss_weights: 'gaze=-1': expected modality=w with w >= 0, e.g. gaze=4"},
           {"'model.loss_weights=[eye=2]'", "model.loss_weights: 'eye=2' names no modality of the model"}}) {
    r = egom2p_cli(train + " --set out=" + (dir / "pt_weights").string() + " --set train.steps=1 --set " + set);
    INFO(set << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(error));
    CHECK_FALSE(fs::exists(dir / "pt_weights" / "model.pt"));
  }
  // model.code_embeddings reads each tokenizer's code vectors: refused while the database's gaze
  // tokens come from weights retrained since; on a database of the current tokenizers it trains,
  // and the model loads again (its vectors from the same tokenizers) for predict.
  r = egom2p_cli(train + " --set out=" + (dir / "pt_codes").string() +
                 " --set train.steps=2 --set model.code_embeddings=true");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("the gaze tokenizer is") && Contains("its code vectors would not match the tokens"));
  const std::string db_now = (dir / "tokens_now").string();
  REQUIRE(egom2p_cli(std::regex_replace(tokenize, std::regex("out=" + db + " "), "out=" + db_now + " ")).exit_code ==
          0);
  r = egom2p_cli(std::regex_replace(train, std::regex("tokens=" + db + " "), "tokens=" + db_now + " ") +
                 " --set out=" + (dir / "pt_codes").string() + " --set train.steps=2 --set model.code_embeddings=true");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("2 steps (2 this run) in"));
  const fs::path clips_train = dir / "clips" / "synth_full" / "train";
  r = egom2p_cli("predict --checkpoint " + (dir / "pt_codes").string() + " --input " +
                 fs::directory_iterator(clips_train)->path().string() + " --target gaze --conditions rgb --out " +
                 (dir / "pred_codes").string());
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir / "pred_codes" / "gaze.csv"));
  // Benchmark evaluation of that model on the clips it was tokenized from: the video tasks with
  // their baselines, the tables in three formats. (Gaze was retrained since: refused below.)
  const std::string eval = "eval --config " + root + "/configs/eval/synth.yaml --set eval.checkpoint=" + pt +
                           " --set eval.max_clips=2 --set eval.batch=2 --set eval.split=train";
  r = egom2p_cli(eval +
                 " --set 'eval.tasks=[rgb->depth,depth->rgb]' --set eval.sweep_steps=[2] --set eval.sweep_cfg=[1.0]"
                 " --set 'eval.target_cfg=[depth=2.5]'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* row :
       {"### rgb->depth (2 clips)", "### depth->rgb (2 clips)", "| EgoM2P (steps 6, cfg 2.5) |",
        "| EgoM2P (steps 6, cfg 2) |", "| EgoM2P (steps 2, cfg 1) |", "| EgoM2P unconditional |",
        "| per-clip mean depth |", "| mean frame |", "| tokenizer (ground-truth tokens, the ceiling) |",
        "| per-position code prior (training tokens) | - | - |", "abs_rel", "delta1", "psnr", "ssim"})
    CHECK_THAT(r.output, Contains(row));
  // The control: the first row's decoding from the other clip's conditions.
  CHECK_THAT(r.output, Contains("| EgoM2P (steps 6, cfg 2.5), another ") && Contains("'s rgb |") &&
                           Contains("| EgoM2P (steps 6, cfg 2), another ") && Contains("'s depth |"));
  const std::string json = egom2p::test::read_text(dir / "pt" / "eval-train" / "eval.json");
  CHECK_THAT(json, Contains("\"task\": \"depth->rgb\"") && Contains("\"psnr\": "));
  CHECK_THAT(json, Contains("{\"method\": \"per-position code prior (training tokens)\", \"seconds_per_clip\": null, "
                            "\"metrics\": {\"target_ce\": "));
  CHECK_THAT(egom2p::test::read_text(dir / "pt" / "eval-train" / "eval.csv"),
             Contains("task,clips,method,metric,value\nrgb->depth,2,\"EgoM2P (steps 6, cfg 2.5)\",abs_rel,"));
  // Chained decoding (gaze on the way: its tokens need no tokenizer) and the mean of 2 draws; the
  // paired comparison with the first row follows each table, in the CSV too. No prior row asked.
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->gaze->depth]' --set eval.video_samples=2 --set eval.out=" +
                 (dir / "eval_via").string() + " --set eval.token_prior=false");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, !Contains("per-position code prior"));
  CHECK_THAT(r.output, Contains("), another ") && Contains("'s rgb |"));  // a chain's control: rgb, then its way
  CHECK_THAT(r.output, Contains("### rgb->gaze->depth (2 clips)") &&
                           Contains("| EgoM2P (steps 6, cfg 2, mean of 2) |") &&
                           Contains("| EgoM2P unconditional (mean of 2) |") &&
                           Contains("Paired with EgoM2P (steps 6, cfg 2, mean of 2) on the same clips"));
  // Beside the chain's unconditional row, the direct one: depth decoded without gaze on the way.
  CHECK_THAT(r.output, Contains("| EgoM2P unconditional, depth directly (mean of 2) |"));
  CHECK_THAT(egom2p::test::read_text(dir / "eval_via" / "eval.csv"),
             Contains(",abs_rel_minus_first,") && Contains(",abs_rel_minus_first_ci95,"));
  CHECK_THAT(egom2p::test::read_text(dir / "eval_via" / "eval.json"),
             Contains("\"video_samples\": 2") && Contains("\"via_samples\": 1") &&
                 Contains("\"minus_first\": {\"abs_rel\": {\"mean\": "));
  // Without the control and the tokenizer's row, those rows are gone and the others stay.
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->depth]' --set eval.other_conditions=false" +
                 " --set eval.tokenizer_reference=false --set eval.out=" + (dir / "eval_nocontrol").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, !Contains("), another ") && !Contains("| tokenizer (ground-truth tokens") &&
                           Contains("| EgoM2P unconditional |") && Contains("| per-clip mean depth |"));
  // The run's top-level seed picks the draws: the same seed gives the same table, another seed
  // other draws (the mean of 2 draws at the sampling temperature).
  const auto drawn_abs_rel = [&](const std::string& seed, const std::string& out) {
    const auto run =
        egom2p_cli(eval + " --set 'eval.tasks=[rgb->depth]' --set eval.video_samples=2 --set seed=" + seed +
                   " --set eval.other_conditions=false --set eval.out=" + (dir / out).string());
    INFO(run.output);
    REQUIRE(run.exit_code == 0);
    const std::string csv = egom2p::test::read_text(dir / out / "eval.csv");
    std::smatch m;
    REQUIRE(std::regex_search(
        csv, m, std::regex(R"re(rgb->depth,2,"EgoM2P \(steps 6, cfg 2, mean of 2\)",abs_rel,([^\n]+))re")));
    return m[1].str();
  };
  const std::string seed0 = drawn_abs_rel("0", "eval_seed0");
  CHECK(drawn_abs_rel("0", "eval_seed0_again") == seed0);
  CHECK(drawn_abs_rel("1", "eval_seed1") != seed0);
  CHECK_THAT(egom2p::test::read_text(dir / "eval_seed1" / "eval.json"),
             Contains("\"precision\": \"bf16\", \"sampling\": \"egom2p\", \"seed\": 1}"));
  // The draws of the way must share the target's draws evenly.
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->gaze->depth]' --set eval.video_samples=2 --set eval.via_samples=3");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output,
             Contains("eval.via_samples 3 does not divide the 2 draws of task rgb->gaze->depth (video_samples)"));
  // Training tokens that cannot be read (an index file gone): the prior row is left out, with a
  // warning that names the file; the rest of the evaluation runs.
  const fs::path index = fs::path(db) / "synth_full" / "train" / "index-00000.bin";
  REQUIRE(fs::exists(index));
  fs::rename(index, index.string() + ".away");
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->depth]' --set eval.out=" + (dir / "eval_noprior").string());
  fs::rename(index.string() + ".away", index);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("eval: no per-position prior row: ") && Contains("index-00000.bin") &&
                           Contains("| EgoM2P unconditional |") && !Contains("| per-position code prior"));
  for (const auto& [task, error] : std::vector<std::pair<std::string, std::string>>{
           {"rgb->depth->depth", "depth is both a condition and the target"},
           {"rgb->rgb->depth", "rgb appears twice"},
           {"rgb->->depth", "expected conditions->target"},
           {"rgb->gaze,cam->depth", "one modality per step between the arrows"}}) {
    r = egom2p_cli(eval + " --set 'eval.tasks=[\"" + task + "\"]'");
    INFO(task << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(error));
  }
  for (const auto& [set, error] : std::vector<std::pair<std::string, std::string>>{
           {"eval.sequence_samples=0", "eval.sequence_samples: must be > 0, got 0"},
           {"eval.sample_temperature=0", "eval.sample_temperature: must be > 0, got 0"},
           {"eval.via_samples=0", "eval.via_samples: must be > 0, got 0"},
           {"eval.precision=fp16", "eval.precision: must be one of bf16, fp32, got 'fp16'"},
           {"'eval.target_cfg=[cam]'", "eval.target_cfg: 'cam': expected modality=w, e.g. cam=3.0"},
           {"'eval.target_cfg=[cam=high]'", "eval.target_cfg: 'cam=high': expected modality=w"}}) {
    r = egom2p_cli(eval + " --set " + set);
    INFO(set << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(error));
  }
  // One clip through predict: the target's files, the prediction as a clip, a visualization,
  // and the clip-folder metrics on it against the ground truth.
  const fs::path one = fs::path(dir / "clips" / "synth_full" / "train");
  const std::string clip_id = fs::directory_iterator(one)->path().filename().string();
  const std::string pred = (dir / "pred").string();
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target depth --out " +
                 pred + " --conditions rgb --steps 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("predict: depth from rgb of ") && Contains("(320 tokens, 2 steps, cfg 2)") &&
                           Contains("tokenize ") && Contains(" s in all"));
  for (const char* file : {"depth/000000.png", "depth/000015.png", "depth_colour.mp4", "visualization.mp4"})
    CHECK(fs::exists(fs::path(pred) / file));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target depth --out " +
                 (dir / "pred_via").string() + " --conditions rgb --steps 2 --via gaze --samples 2");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("(320 tokens, 2 steps, cfg 2, via gaze, mean of 2 draws)"));
  CHECK(fs::exists(dir / "pred_via" / "depth" / "000015.png"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target depth --out " +
                 (dir / "pred_via2").string() + " --conditions rgb --steps 2 --via gaze --samples 2 --via-samples 2");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir / "pred_via2" / "depth" / "000015.png"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target depth --out " +
                 (dir / "pred_via3").string() + " --conditions rgb --via gaze --samples 4 --via-samples 3");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--via-samples 3 does not divide --samples 4: expected a divisor"));
  CHECK_FALSE(fs::exists(dir / "pred_via3"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() +
                 " --target depth --conditions rgb --via rgb");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--via rgb: a modality on the way is neither a condition nor the target"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target depth --samples 0");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--samples: must be > 0, got 0"));
  const fs::path pred_clip = fs::path(pred) / "clips" / "synth_full" / "train" / clip_id;
  CHECK(fs::exists(pred_clip / "meta.yaml"));
  r = egom2p_cli("metrics depth --gt " + (one / clip_id).string() + " --pred " + pred_clip.string());
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("metrics depth: mean over clips:  abs_rel ") && Contains("delta1"));
  r = egom2p_cli("metrics rgb --gt " + one.string() + " --pred " + one.string());
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("metrics rgb: 3 clip(s)") && Contains("psnr 100  ssim 1"));
  r = egom2p_cli("metrics gaze --gt " + one.string() + " --pred " + pred_clip.string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains(pred_clip.string() + ": the clip has no gaze"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() +
                 " --target depth --conditions depth");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("depth is both a condition and the target"));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (dir / "nowhere.mp4").string() + " --target depth");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("nowhere.mp4: no such clip folder or footage"));
  r = egom2p_cli("metrics depth --gt " + (dir / "no_images").string() + " --pred " + pred_clip.string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("no_images: neither a clip folder (meta.yaml) nor a folder of clip folders"));
  r = egom2p_cli("metrics rgb --gt " + (one / clip_id).string() + " --pred " + (one / clip_id).string() +
                 " --network fvd=" + (dir / "i3d.pt").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("fvd: not computed on") && Contains("1 clip(s) in common"));
  r = egom2p_cli("metrics rgb --gt " + one.string() + " --pred " + one.string() + " --network fid=x.pt");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--network fid: rgb has no such metric (it has: fvd, lpips)"));
  r = egom2p_cli("metrics clips --modality depth --gt " + (one / clip_id).string() + " --pred " + pred_clip.string());
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("metrics depth: mean over clips:  abs_rel "));
  r = egom2p_cli("predict --checkpoint " + pt + " --input " + (one / clip_id).string() + " --target cam");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("the model has no modality 'cam'"));
  const std::string rec = (dir / "rec").string();
  r = egom2p_cli("reconstruct --input " + (one / clip_id).string() + " --out " + rec +
                 " --depth given --cam given --stride 2");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("16 frames, 16384 points fused") && Contains("s for the 2 s clip"));
  CHECK(fs::exists(fs::path(rec) / "fused.ply"));
  CHECK(fs::exists(fs::path(rec) / "frame_15.ply"));
  r = egom2p_cli("reconstruct --input " + (one / clip_id).string() + " --out " + rec);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--checkpoint is needed to predict depth or cam"));
  // A clip without what the reconstruction needs: meta.yaml without that line; each is named.
  auto clip_without = [&](const std::string& meta_line) {
    const fs::path copy = dir / ("without_" + std::to_string(std::hash<std::string>{}(meta_line))) / clip_id;
    fs::create_directories(copy.parent_path());
    fs::copy(one / clip_id, copy, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    std::istringstream meta(egom2p::test::read_text(copy / "meta.yaml"));
    std::string kept, line;
    // A modality's entry ("  depth:") goes with its parameters ("depth: {...}").
    const std::string params = meta_line.rfind("  ", 0) == 0 ? meta_line.substr(2) + " {" : meta_line;
    while (std::getline(meta, line))
      if (line.rfind(meta_line, 0) != 0 && line.rfind(params, 0) != 0) kept += line + "\n";
    std::ofstream(copy / "meta.yaml") << kept;
    return copy.string();
  };
  for (const auto& [meta_line, error] : std::vector<std::pair<std::string, std::string>>{
           {"intrinsics:", "the clip has no intrinsics"},
           {"  rgb:", "the clip has no rgb to reconstruct from"},
           {"  depth:", "the clip has no depth (needed by --depth given / --metric fit)"},
           {"  cam:", "the clip has no cam (--cam given)"}}) {
    INFO(meta_line);
    const std::string input = clip_without(meta_line);
    r = egom2p_cli("reconstruct --input " + input + " --out " + rec + " --depth given --cam given");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Contains(input + ": " + error));
  }
  r = egom2p_cli("reconstruct --checkpoint " + pt + " --input " + (one / clip_id).string() + " --out " + rec);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("the model has no modality 'cam'"));
  r = egom2p_cli("bench predict --checkpoint " + pt + " --split train --tasks 'rgb->depth' --repeats 1");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("rgb->depth") && Contains("detokenize_s") && Contains("1 step is ") &&
                           Contains("faster than 12 steps (cfg 2)"));
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->gaze]'");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("the gaze tokenizer is crc32c:") && Contains("but the token database " + db));
  r = egom2p_cli(eval + " --set eval.clips=" + (dir / "nowhere").string() + " --set 'eval.tasks=[rgb->depth]'");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("nowhere: no clip store (eval.clips"));
  r = egom2p_cli(eval + " --set eval.split=test --set 'eval.tasks=[rgb->depth]'");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("no clips of split 'test' have rgb, depth (eval task rgb->depth)"));
  r = egom2p_cli(eval + " --set eval.tasks=[rgb-cam]");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("eval task 'rgb-cam': expected conditions->target"));
  r = egom2p_cli(eval + " --set 'eval.tasks=[rgb->imu]'");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("the model has no modality 'imu' (it has rgb, depth, gaze)"));
  r = egom2p_cli(eval + " --set eval.checkpoint=" + (dir / "clips").string());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("not a pretraining run folder"));
  // Post-training: another run starts from those weights (a fresh schedule).
  r = egom2p_cli(train + " --set out=" + (dir / "post").string() + " --set train.steps=2 --init " + pt);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("initialised from " + pt + "/model.pt") && Contains("2 steps (2 this run) in"));
  r = egom2p_cli(train + " --set out=" + (dir / "post2").string() + " --set model.dim=24 --set model.heads=4 --init " +
                 pt);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains("model.pt: not weights of this model / config"));
  // Killed (SIGKILL, no chance to clean up) after its second checkpoint; --resume continues.
  const std::string killed = (dir / "killed").string();
  egom2p::test::write_text(dir / "kill.sh", std::string(EGOM2P_BINARY) + " " + train + " --set out=" + killed +
                                                " --set train.steps=100000 > /dev/null 2>&1 &\npid=$!\n"
                                                "while [ ! -d " +
                                                killed +
                                                "/checkpoints/step_0000000004 ]; do sleep 0.05; done\n"
                                                "kill -9 $pid\nwait $pid\nexit 0\n");
  REQUIRE(run_command("bash " + (dir / "kill.sh").string()).exit_code == 0);
  r = egom2p_cli(train + " --set out=" + killed + " --set train.steps=30 --resume");
  CHECK(r.exit_code == 0);
  // The kill lands at step 4's checkpoint or a little later (a poll every 50 ms, ~40 steps/s):
  // the run resumes at its last whole checkpoint and does the rest.
  std::smatch resumed;
  REQUIRE(std::regex_search(r.output, resumed, std::regex("resumed at step (\\d+)")));
  const int at_step = std::stoi(resumed[1].str());
  CHECK(at_step >= 4);
  CHECK(at_step % 2 == 0);  // checkpoint_every 2
  CHECK_THAT(r.output, Contains("30 steps (" + std::to_string(30 - at_step) + " this run) in"));
  // Wrong before the first step: a config error (exit 2), a database of another layout (exit 1).
  r = egom2p_cli(train + " --set out=" + pt + " --set model.heads=5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("heads: dim 48 is not a multiple of heads 5"));
  r = egom2p_cli(train + " --set out=" + (dir / "pt3").string() + " --set modalities.rgb.frames=8");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Contains(db + "/manifest.yaml: 'rgb' was tokenized with 1000 codes on a 5x8x8 grid; the "
                                     "config expects 1000 codes on 3x8x8"));
  CHECK_FALSE(fs::exists(dir / "pt3" / "checkpoints"));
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
