// Slow (label `slow`, budget ~90 s on 2 cores): `egom2p demo` end to end at a minimal size (a
// few short recordings, a few steps per stage): every stage's output exists, the report names
// every picture it draws, and a second run reuses every stage.
#include "tests/test_support.h"

#include <filesystem>
#include <regex>

namespace fs = std::filesystem;
using egom2p::test::read_text;
using egom2p::test::run_command;

namespace {

const char* kMinimal =
    " --set 'demo.tokenizer_steps=[3,3,2,2]' --set demo.pretrain_steps=3 --set demo.pretrain_batch=8"
    " --set demo.eval_clips=2 --set 'demo.synth_set=[synth.full.recordings=7,synth.full.seconds=4,"
    "synth.nogaze.recordings=1,synth.nogaze.seconds=4,synth.nodepth.recordings=1,synth.nodepth.seconds=4,"
    "synth.noisy.recordings=1,synth.noisy.seconds=4]' --set 'demo.stage_set=[runtime.threads=2]'";

std::string demo(const fs::path& out, const std::string& extra = "") {
  return std::string(EGOM2P_BINARY) + " demo --config " EGOM2P_SOURCE_DIR "/configs/demo.yaml --out " + out.string() +
         kMinimal + extra;
}

}  // namespace

TEST_CASE("demo: the whole pipeline at a minimal size, then a re-run that reuses every stage", "[slow][demo]") {
  egom2p::test::TempDir dir;
  const fs::path out = dir / "demo";
  const auto first = run_command(demo(out));
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  for (const char* path :
       {"synth", "clips/synth_full/val", "tokenizers/cam/tokenizer.pt", "tokenizers/gaze/tokenizer.pt",
        "tokenizers/rgb/tokenizer.pt", "tokenizers/depth/tokenizer.pt", "tokens/manifest.yaml", "pretrain/model.pt",
        "pretrain/train_log.csv", "eval/eval.md", "eval/eval.json", "predict/rgb-cam/cam_tum.txt",
        "predict/rgb-gaze/gaze.csv", "predict/rgb-depth/visualization.mp4", "predict/depth-rgb/visualization.mp4",
        "reconstruct/fused.ply", "report.md", "report.html"})
    CHECK(fs::exists(out / path));
  // Every picture the report shows exists and is in both files; the tables are filled.
  const std::string md = read_text(out / "report.md"), html = read_text(out / "report.html");
  const std::regex image(R"(!\[[^\]]*\]\((report/[a-z_-]+\.png)\))");
  size_t pictures = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), image); it != std::sregex_iterator(); ++it, ++pictures) {
    const std::string png = (*it)[1];
    CHECK(fs::file_size(out / png) > 1000);
    CHECK(html.find("src=\"" + png + "\"") != std::string::npos);
  }
  CHECK(pictures == 8);  // losses, trajectory, gaze, 4 prediction stills, point cloud
  for (const char* text : {"| cam | ate_m", "| gaze | codes_used", "rgb->cam (2 clips)", "rgb->gaze (2 clips)",
                           "rgb->depth (2 clips)", "depth->rgb (2 clips)", "static camera", "EgoM2P unconditional",
                           "points, `reconstruct/fused.ply`"})
    CHECK(md.find(text) != std::string::npos);
  CHECK(html.find("<table>") != std::string::npos);

  const auto second = run_command(demo(out));
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  CHECK(second.output.find("[18/19] reconstruct            reused") != std::string::npos);
  CHECK(second.output.find("done in") != std::string::npos);  // the report alone ran again
  CHECK(read_text(out / "report.md").find("reused (earlier run)") != std::string::npos);
}

TEST_CASE("demo: a failing stage names itself, its log and its command; a bad key is refused", "[slow][demo]") {
  egom2p::test::TempDir dir;
  const auto bad_key = run_command(demo(dir / "a", " --set 'demo.tokenizer_steps=[3,3]'"));
  CHECK(bad_key.exit_code == 2);
  CHECK(bad_key.output.find("demo.tokenizer_steps") != std::string::npos);
  const auto three = run_command(demo(dir / "a", " --set 'demo.tokenizer_steps=[3,3,2]'"
                                                 " --set 'demo.tokenizers=[tokenizers/cam_tiny.yaml,"
                                                 "tokenizers/gaze_tiny.yaml,tokenizers/rgb_tiny.yaml]'"));
  CHECK(three.exit_code == 2);
  CHECK(three.output.find("demo.tokenizers: expected the 4 tokenizers cam, gaze, rgb, depth") != std::string::npos);
  const auto no_val = run_command(demo(dir / "a", " --set demo.tokenizer_train_val_clips=0"));
  CHECK(no_val.exit_code == 2);
  CHECK(no_val.output.find("demo.tokenizer_train_val_clips: must be > 0, got 0") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "a" / "synth"));  // refused before any stage ran
  // A synth config that does not exist: the first stage fails.
  const auto failing = run_command(demo(dir / "b", " --set demo.synth=no/such.yaml"));
  INFO(failing.output);
  CHECK(failing.exit_code == 1);
  CHECK(failing.output.find("demo stage 'synth' failed") != std::string::npos);
  CHECK(failing.output.find("logs/synth.log") != std::string::npos);
  CHECK(failing.output.find("no/such.yaml") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "b" / ".demo" / "synth.done"));
}
