// Slow (label `slow`, budget ~120 s on 2 cores; 91 s in .ci/run): `egom2p demo` end to end at a minimal size (a
// few short recordings, a few steps per stage): every stage's output exists, the report names
// every picture it draws, a second run reuses every stage, a rerun training stage resumes, a stage
// with other settings starts from scratch (demo.pretrain_set / eval_set reach their stage alone),
// --quick has its own folder, and a killed demo leaves no stage running.
#include "tests/test_support.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using egom2p::test::read_text;
using egom2p::test::run_command;

namespace {

const char* kMinimal =
    " --set 'demo.tokenizer_steps=[2,2,3,3]' --set demo.pretrain_steps=3 --set demo.pretrain_batch=8"
    " --set demo.eval_clips=2 --set 'demo.synth_set=[synth.full.recordings=7,synth.full.seconds=4,"
    "synth.nogaze.recordings=1,synth.nogaze.seconds=4,synth.nodepth.recordings=1,synth.nodepth.seconds=4,"
    "synth.noisy.recordings=1,synth.noisy.seconds=4]' --set 'demo.test_synth_set=[seed=7007,synth.warmup_s=1,"
    "synth.full.recordings=2,synth.full.seconds=2.1,synth.nogaze.recordings=0,synth.nodepth.recordings=0,"
    "synth.noisy.recordings=0]' --set 'demo.stage_set=[runtime.threads=2]'";

// `egom2p demo` with the shipped config and `settings` (--set ... options) into `out`.
// An empty `out`: the config's (or --quick's) default folder.
std::string demo_command(const fs::path& out, const std::string& settings) {
  return std::string(EGOM2P_BINARY) + " demo --config " EGOM2P_SOURCE_DIR "/configs/demo.yaml" +
         (out.empty() ? std::string() : " --out " + out.string()) + settings;
}

std::string demo(const fs::path& out, const std::string& extra = "") { return demo_command(out, kMinimal + extra); }

}  // namespace

TEST_CASE("demo: the whole pipeline at a minimal size, then a re-run that reuses every stage", "[slow][demo]") {
  egom2p::test::TempDir dir;
  const fs::path out = dir / "demo";
  const auto first = run_command(demo(out));
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  for (const char* path : {"synth",
                           "clips/synth_full/val",
                           "test_synth",
                           "test_clips/synth_full/test",
                           "tokenizers/cam/tokenizer.pt",
                           "tokenizers/gaze/tokenizer.pt",
                           "tokenizers/rgb/tokenizer.pt",
                           "tokenizers/depth/tokenizer.pt",
                           "tokens/manifest.yaml",
                           "pretrain/model.pt",
                           "pretrain/train_log.csv",
                           "eval/eval.md",
                           "eval/eval.json",
                           "predict/rgb-cam/cam_tum.txt",
                           "predict/rgb-gaze/gaze.csv",
                           "predict/rgb-depth/visualization.mp4",
                           "predict/depth-rgb/visualization.mp4",
                           "reconstruct/fused.ply",
                           "report.md",
                           "report.html"})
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
  CHECK(pictures == 8);  // losses, the camera's and the gaze's plots, 4 prediction stills, point cloud
  for (const char* plot : {"report/rgb-cam_plot.png", "report/rgb-gaze_plot.png"})  // by the target modalities
    CHECK(md.find(plot) != std::string::npos);
  for (const char* text :
       {"| cam | ate_m", "| gaze | codes_used", "rgb->cam (2 clips)", "rgb->gaze (2 clips)", "rgb->depth (2 clips)",
        "depth->rgb (2 clips)", "static camera", "EgoM2P unconditional", "points, `reconstruct/fused.ply`"})
    CHECK(md.find(text) != std::string::npos);
  CHECK(html.find("<table>") != std::string::npos);
  // The benchmark ran on the held-out test recordings: their two clips, not the val split's.
  CHECK(md.find("on split test") != std::string::npos);
  const std::string json = read_text(out / "eval" / "eval.json");
  CHECK(json.find("\"split\": \"test\"") != std::string::npos);
  CHECK(json.find("\"clip_store\": \"" + (out / "test_clips").string() + "\"") != std::string::npos);

  const auto second = run_command(demo(out));
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  CHECK(second.output.find("[20/21] reconstruct            reused") != std::string::npos);
  CHECK(second.output.find("done in") != std::string::npos);  // the report alone ran again
  CHECK(read_text(out / "report.md").find("reused (earlier run)") != std::string::npos);

  // A training stage run again (as after a killed demo) continues from its last checkpoint, and
  // its log keeps one row per step.
  fs::remove(out / ".demo" / "pretrain.done");
  const auto third = run_command(demo(out));
  INFO(third.output);
  REQUIRE(third.exit_code == 0);
  CHECK(read_text(out / "logs" / "pretrain.log").find("resumed at step 3") != std::string::npos);
  std::istringstream log(read_text(out / "pretrain" / "train_log.csv"));
  std::string row;
  std::set<std::string> steps;
  size_t rows = 0;
  std::getline(log, row);  // the header
  for (; std::getline(log, row); ++rows) steps.insert(row.substr(0, row.find(',')));
  CHECK(rows > 0);
  CHECK(steps.size() == rows);
  // That rerun stage's readers start from scratch instead of being reused; the stages before it
  // are reused.
  CHECK(third.output.find("[15/21] eval                   pretrain, which it reads, ran again: starting it from "
                          "scratch") != std::string::npos);
  CHECK(third.output.find("[20/21] reconstruct            pretrain, which it reads, ran again") != std::string::npos);
  CHECK(third.output.find("[13/21] tokenize               reused") != std::string::npos);

  // Other settings of a stage: the stages before it are reused; it and the ones after it start
  // from scratch, a training stage too (it must not resume the other settings' checkpoint).
  // demo.pretrain_set reaches the pretraining stage alone, after the demo's own settings.
  const std::string four_steps = " --set demo.pretrain_steps=4 --set 'demo.pretrain_set=[train.log_every=2]'";
  const auto fourth = run_command(demo(out, four_steps));
  INFO(fourth.output);
  REQUIRE(fourth.exit_code == 0);
  CHECK(fourth.output.find("[13/21] tokenize               reused") != std::string::npos);
  CHECK(fourth.output.find("[14/21] pretrain               its command line or config differs from the earlier run's: "
                           "starting it from scratch (removed " +
                           (out / "pretrain").string() + ")") != std::string::npos);
  const std::string pretrain_log = read_text(out / "logs" / "pretrain.log");
  CHECK(pretrain_log.find("resumed") == std::string::npos);
  CHECK(read_text(out / "pretrain" / "config.yaml").find("\n  steps: 4  #") != std::string::npos);
  CHECK(fs::exists(out / "eval" / "eval.md"));
  const std::string pretrain_command = read_text(out / ".demo" / "pretrain.command");
  CHECK(pretrain_command.find("train.steps=4\n") != std::string::npos);
  const size_t own_setting = pretrain_command.find("train.log_every=2\n");
  CHECK(own_setting != std::string::npos);
  CHECK(own_setting > pretrain_command.find("train.checkpoint_every="));
  CHECK(read_text(out / "pretrain" / "config.yaml").find("\n  log_every: 2  #") != std::string::npos);
  CHECK(read_text(out / ".demo" / "tokenize.command").find("log_every") == std::string::npos);

  // An edited config file counts as other settings, though the command line is the same.
  const fs::path eval_config = dir / "eval.yaml";
  egom2p::test::write_text(eval_config, "base: " EGOM2P_SOURCE_DIR "/configs/eval/synth.yaml\n");
  const std::string with_eval = four_steps + " --set demo.eval=" + eval_config.string();
  const auto fifth = run_command(demo(out, with_eval));
  INFO(fifth.output);
  REQUIRE(fifth.exit_code == 0);
  CHECK(fifth.output.find("[14/21] pretrain               reused") != std::string::npos);
  egom2p::test::write_text(eval_config, "base: " EGOM2P_SOURCE_DIR "/configs/eval/synth.yaml\nseed: 5\n");
  const auto sixth = run_command(demo(out, with_eval));
  INFO(sixth.output);
  REQUIRE(sixth.exit_code == 0);
  CHECK(sixth.output.find("[14/21] pretrain               reused") != std::string::npos);
  CHECK(sixth.output.find("[15/21] eval                   its command line or config differs") != std::string::npos);

  // Another rgb tokenizer: the other three tokenizers are reused (no stage they read ran); what
  // reads the rgb tokenizer starts from scratch.
  const std::string other_rgb = with_eval + " --set 'demo.tokenizer_steps=[3,2,3,3]'";
  const auto seventh = run_command(demo(out, other_rgb));
  INFO(seventh.output);
  REQUIRE(seventh.exit_code == 0);
  for (const char* reused : {"[ 7/21] tokenizer_depth        reused", "[10/21] tokenizer_eval_gaze    reused",
                             "[11/21] tokenizer_cam          reused"})
    CHECK(seventh.output.find(reused) != std::string::npos);
  CHECK(seventh.output.find("[ 5/21] tokenizer_rgb          its command line or config differs") != std::string::npos);
  CHECK(seventh.output.find("[ 6/21] tokenizer_eval_rgb     tokenizer_rgb, which it reads, ran again") !=
        std::string::npos);
  CHECK(seventh.output.find("[13/21] tokenize               tokenizer_rgb, which it reads, ran again") !=
        std::string::npos);
  CHECK(seventh.output.find("[14/21] pretrain               tokenize, which it reads, ran again") != std::string::npos);

  // A finished stage without a record (a folder from before records were kept) is redone; no
  // stage reads a prediction, so the rest is reused.
  fs::remove(out / ".demo" / "predict_rgb-cam.command");
  const auto eighth = run_command(demo(out, other_rgb));
  INFO(eighth.output);
  REQUIRE(eighth.exit_code == 0);
  CHECK(eighth.output.find("[16/21] predict_rgb-cam        the earlier run did not record its command line: starting "
                           "it from scratch (removed " +
                           (out / "predict" / "rgb-cam").string() + ")") != std::string::npos);
  CHECK(eighth.output.find("[17/21] predict_rgb-gaze       reused") != std::string::npos);
  CHECK(fs::exists(out / "predict" / "rgb-cam" / "cam_tum.txt"));

  // demo.eval_set: the benchmark alone starts again, with it; the model and predictions are reused.
  const auto ninth = run_command(demo(out, other_rgb + " --set 'demo.eval_set=[eval.cfg=1.5]'"));
  INFO(ninth.output);
  REQUIRE(ninth.exit_code == 0);
  CHECK(ninth.output.find("[14/21] pretrain               reused") != std::string::npos);
  CHECK(ninth.output.find("[15/21] eval                   its command line or config differs") != std::string::npos);
  CHECK(ninth.output.find("[16/21] predict_rgb-cam        reused") != std::string::npos);
  CHECK(read_text(out / "eval" / "eval.json").find("\"cfg\": 1.5,") != std::string::npos);
}

TEST_CASE("demo: --quick writes beside the full demo's folder, not into it", "[slow][demo]") {
  egom2p::test::TempDir dir;
  // A synth config that does not exist stops the demo at its first stage, after it chose its folder.
  const auto quick = run_command(demo_command("", "") + " --quick --set out=" + (dir / "runs" / "demo/").string() +
                                 " --set demo.synth=no/such.yaml");
  INFO(quick.output);
  CHECK(quick.exit_code == 1);
  CHECK(fs::exists(dir / "runs" / "demo_quick" / "logs" / "synth.log"));
  CHECK_FALSE(fs::exists(dir / "runs" / "demo"));
}

TEST_CASE("demo: a failing stage names itself, its log and its command, a bad key is refused", "[slow][demo]") {
  egom2p::test::TempDir dir;
  const auto bad_key = run_command(demo(dir / "a", " --set 'demo.tokenizer_steps=[3,3]'"));
  CHECK(bad_key.exit_code == 2);
  CHECK(bad_key.output.find("demo.tokenizer_steps") != std::string::npos);
  const auto three = run_command(demo(dir / "a",
                                      " --set 'demo.tokenizer_steps=[3,3,2]'"
                                      " --set 'demo.tokenizers=[tokenizers/cam_tiny.yaml,"
                                      "tokenizers/gaze_tiny.yaml,tokenizers/rgb_tiny.yaml]'"));
  CHECK(three.exit_code == 2);
  CHECK(three.output.find("demo.predict_tasks: 'rgb->depth' names depth, which no tokenizer of demo.tokenizers codes "
                          "(they code: cam, gaze, rgb)") != std::string::npos);
  const auto twice =
      run_command(demo(dir / "a",
                       " --set 'demo.tokenizer_steps=[3,3]'"
                       " --set 'demo.tokenizers=[tokenizers/cam_tiny.yaml,tokenizers/cam_tiny_motion.yaml]'"));
  CHECK(twice.exit_code == 2);
  CHECK(twice.output.find("demo.tokenizers: two tokenizers of cam (tokenizers/cam_tiny_motion.yaml)") !=
        std::string::npos);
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

namespace {
// The pid of a live (not zombie) process whose command line contains `needle`, or 0.
pid_t find_process(const std::string& needle) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = read_text(e.path() / "cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(needle) == std::string::npos || cmdline.find(" demo ") != std::string::npos) continue;
    const std::string stat = read_text(e.path() / "stat");
    const size_t paren = stat.rfind(')');
    if (paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'Z') continue;
    return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}
}  // namespace

TEST_CASE("demo: a killed demo takes its running stage with it", "[slow][demo]") {
  egom2p::test::TempDir dir;
  const fs::path out = dir / "killed";
  // The default synth stage (46 recordings) runs for half a minute: long enough to be caught.
  const std::string command = demo_command(out, "") + " > /dev/null 2>&1";
  const pid_t demo_pid = ::fork();
  REQUIRE(demo_pid >= 0);
  if (demo_pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const std::string stage = (out / "synth").string();
  pid_t stage_pid = 0;
  for (int i = 0; i < 200 && stage_pid == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stage_pid = find_process(stage);
  }
  ::kill(demo_pid, SIGKILL);
  ::waitpid(demo_pid, nullptr, 0);
  REQUIRE(stage_pid != 0);
  pid_t left = stage_pid;
  for (int i = 0; i < 60 && left != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    left = find_process(stage);
  }
  if (left != 0) ::kill(left, SIGKILL);  // do not leave it running after a failure
  CHECK(left == 0);
}
