// `egom2p demo [--config configs/demo.yaml] [--quick]`: the whole EgoM2P pipeline on the
// embedded synthetic data — synth -> curate -> the four tokenizers -> tokenize -> pretraining ->
// the benchmark tasks -> predictions and a 4D reconstruction of one clip -> report.md / .html.
// Each stage is this executable run with the stage's command line (so it is exactly what a user
// would type), its output in <out>/logs/<stage>.log. A stage that finished in an earlier run with
// the same command line and config files is reused, so re-running is cheap; one whose command line
// or config changed (other settings) starts from scratch, and so does every stage that reads the
// outputs of one that ran (delete <out>/.demo/<stage>.done to redo a stage and the ones that read it).
#include "app/cli_common.h"
#include "app/demo_report.h"
#include "app/tokenizer_setup.h"

#include "framework/atomic_write.h"
#include "framework/config.h"
#include "framework/config_writer.h"
#include "framework/error.h"
#include "framework/file_read.h"
#include "framework/runtime.h"
#include "framework/text_util.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;

/// `demo:` — the stages' configs (relative to this file's folder) and budgets.
struct DemoConfig {
  std::string synth = "synth/default.yaml";
  std::string curate = "curate/synth.yaml";
  std::vector<std::string> tokenizers;  // one per modality, in the token database's order
  std::vector<int64_t> tokenizer_steps;
  std::string tokenize = "tokenize/synth.yaml";
  std::string pretrain = "pretrain/tiny.yaml";
  int64_t pretrain_steps = 700;
  int64_t pretrain_batch = 32;
  std::string eval = "eval/synth.yaml";
  int64_t eval_clips = 32;
  int64_t tokenizer_eval_clips = 160;
  int64_t tokenizer_train_val_clips = 16;
  double quick = 0.25;                  // --quick: every step budget times this
  std::vector<std::string> synth_set;   // --set overrides of the synth stage
  std::vector<std::string> quick_synth_set;  // ... and with --quick (smaller data)
  // Held-out test recordings (after synth_set): when set, a second synth + curate makes them, and
  // the benchmark runs on them instead of the validation split.
  std::vector<std::string> test_synth_set;
  std::vector<std::string> quick_test_synth_set;  // ... and with --quick
  std::vector<std::string> stage_set;   // --set overrides of every stage (e.g. runtime.threads=2)
  // --set overrides of one stage, after the demo's own: the stages before it are reused.
  std::vector<std::string> pretrain_set;
  std::vector<std::string> eval_set;
  std::vector<std::string> predict_tasks;  // conditions->target, each predicted on one clip
  void visit(ConfigVisitor& v) {
    v.key("synth", synth, "synth config (relative to the demo config's folder)");
    v.key("curate", curate, "curate config of the synthetic recordings");
    v.key("tokenizers", tokenizers, "tokenizer configs, one per modality, in the token database's order");
    v.key("tokenizer_steps", tokenizer_steps, "training steps of each tokenizer (same order)");
    v.key("tokenize", tokenize, "tokenize config");
    v.key("pretrain", pretrain, "pretraining config");
    v.key("pretrain_steps", pretrain_steps, "pretraining steps").positive();
    v.key("pretrain_batch", pretrain_batch, "pretraining samples per step").positive();
    v.key("eval", eval, "benchmark config");
    v.key("eval_clips", eval_clips, "benchmark clips per task (of the test recordings, else of the val split)").positive();
    v.key("tokenizer_eval_clips", tokenizer_eval_clips, "validation clips of each tokenizer's quantization error")
        .positive();
    v.key("tokenizer_train_val_clips", tokenizer_train_val_clips,
          "validation clips of each tokenizer's end-of-training check (printed only: the report's numbers are the "
          "eval stage's on tokenizer_eval_clips)")
        .positive();
    v.key("quick", quick, "--quick multiplies every step budget by this").in_range(0.001, 1);
    v.key("synth_set", synth_set, "overrides of the synth stage (key=value)");
    v.key("quick_synth_set", quick_synth_set, "overrides of the synth stage with --quick");
    v.key("test_synth_set", test_synth_set,
          "overrides (after synth_set) of a second synth stage that makes held-out test recordings, curated into "
          "back-to-back clips of split test; the benchmark runs on them. Empty: it runs on the val split");
    v.key("quick_test_synth_set", quick_test_synth_set, "overrides of the test recordings' synth stage with --quick");
    v.key("stage_set", stage_set, "overrides given to every stage (key=value)");
    v.key("pretrain_set", pretrain_set,
          "overrides of the pretraining stage only (key=value, after the demo's own, e.g. sampler.tasks=[rgb->gaze]): "
          "the stages before it are reused");
    v.key("eval_set", eval_set,
          "overrides of the benchmark stage only (key=value, after the demo's own, e.g. eval.target_cfg=[gaze=1.0])");
    v.key("predict_tasks", predict_tasks, "conditions->target tasks that egom2p predict shows on one clip, e.g. [rgb->cam]");
    if (v.reading() && tokenizer_steps.size() != tokenizers.size())
      v.fail("tokenizer_steps", fmt::format("{} step budgets for {} tokenizers", tokenizer_steps.size(), tokenizers.size()));
  }
};
EGOM2P_REGISTER_CONFIG_SECTION(DemoConfig, "demo", "the stages of egom2p demo");

struct Stage {
  std::string name, what;
  std::vector<std::string> args;  // of this executable
  std::vector<fs::path> outputs;  // what it writes: removed before it is redone with other settings
  std::vector<std::string> reads;  // the earlier stages whose outputs it reads
};

/// Runs `binary` with `args`, output to `log`; shows one updating progress line.
int run_stage(const fs::path& binary, const std::vector<std::string>& args, const fs::path& log,
              const std::string& label) {
  std::fflush(stdout);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  EGOM2P_CHECK(pid >= 0, IoError, "fork failed starting the demo stage {}", label);
  if (pid == 0) {
    // A killed demo takes its running stage with it instead of leaving it to finish unwatched:
    // the stages write atomically, and a rerun continues a training stage from its last
    // checkpoint (`--resume`, which trims its log to it) and starts any other stage again.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>("egom2p")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  const bool tty = ::isatty(1);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (tty) {
      std::printf("\r%s %.0f s", label.c_str(), seconds_since(t0));
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(tty ? 500 : 50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string last_lines(const fs::path& file, size_t n) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  std::string out;
  for (size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i) out += "  " + lines[i] + "\n";
  return out;
}

/// A stage's command line as text, one argument per line (backslashes and newlines escaped, so
/// that two different command lines never give the same text): what `<stage>.command` records.
std::string command_text(const std::vector<std::string>& args) {
  std::string text;
  for (const auto& a : args) {
    for (const char c : a) text += c == '\\' ? "\\\\" : c == '\n' ? "\\n" : std::string(1, c);
    text += '\n';
  }
  return text;
}

/// What `<stage>.command` records: the command line, then every key of each config file it names,
/// resolved with its `base:` chain (`key.path: value` lines, without the keys' docs, so that an
/// edited help text does not count), so that an edited config file counts as other settings too.
std::string stage_fingerprint(const std::vector<std::string>& args) {
  std::string text = command_text(args);
  for (size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] != "--config") continue;
    text += "# " + args[i + 1] + ", resolved:\n";
    try {
      text += ConfigWriter::changed_keys(load_config(args[i + 1]).dump(), "{}");
    } catch (const std::exception& e) {  // the stage itself will refuse it, naming the problem
      text += std::string("# not readable: ") + e.what() + "\n";
    }
  }
  return text;
}

/// `--quick`'s default folder: the config's `out` with `_quick` appended (runs/demo -> runs/demo_quick).
fs::path quick_folder(const std::string& out) {
  fs::path p = fs::path(out).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // a trailing slash
  return p.parent_path() / (p.filename().string() + "_quick");
}

/// A validation clip with every modality (the first of synth_full's val split).
std::string pick_clip(const fs::path& clips) {
  const fs::path val = clips / "synth_full" / "val";
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(val, ec))
    if (fs::exists(e.path() / "meta.yaml") && fs::exists(e.path() / "gaze.csv")) ids.push_back(e.path().string());
  EGOM2P_CHECK(!ids.empty(), DataError, "{}: no validation clip with gaze to predict on", val.string());
  std::sort(ids.begin(), ids.end());
  return ids.front();
}

struct DemoOptions {
  ConfigOptions config;
  bool quick = false;
  std::string out;
};

void run_demo(const GlobalOptions& global, const DemoOptions& o) {
  apply_global_options(global);
  const std::string file = o.config.file.empty() ? "configs/demo.yaml" : o.config.file;
  Config config = load_config(file, o.config.overrides);
  const auto& d = config.section<DemoConfig>("demo");
  // --quick writes next to the full demo, not over it: the two runs' data, tokenizers and model
  // differ, and each stage's settings are checked below, so sharing a folder would redo (and
  // remove) the other's every stage.
  const fs::path out =
      fs::absolute(!o.out.empty() ? fs::path(o.out) : o.quick ? quick_folder(config.out) : fs::path(config.out));
  // The stages run this executable by its path, read now: after a rebuild during the demo, the
  // path holds the new binary that the new shared libraries belong with (/proc/self/exe would
  // stay the old one, and a stage would load the new libraries into it).
  const fs::path binary = fs::read_symlink("/proc/self/exe");
  const fs::path here = fs::absolute(file).parent_path();
  auto cfg = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (here / p).lexically_normal().string(); };
  EGOM2P_CHECK(!d.tokenizers.empty(), UsageError, "{}: demo.tokenizers: empty; list a tokenizer config per modality", file);
  std::vector<std::string> modalities;  // of the tokenizers, in their order
  for (const std::string& t : d.tokenizers) modalities.push_back(tokenizer_modality(load_tokenizer_config(cfg(t))).name());
  auto steps = [&](int64_t n) {
    return std::max<int64_t>(1, o.quick ? static_cast<int64_t>(static_cast<double>(n) * d.quick) : n);
  };
  auto with_common = [&](std::vector<std::string> args, const std::vector<std::string>& own = {}) {
    for (const auto* sets : {&d.stage_set, &own})
      for (const auto& s : *sets) args.insert(args.end(), {"--set", s});
    return args;
  };
  const fs::path clips = out / "clips";
  std::vector<Stage> stages;
  // `egom2p synth` into `dir` with synth_set, then `extra` (for the test recordings), then the
  // matching --quick overrides.
  auto synth_command = [&](const fs::path& dir, const std::vector<std::string>& extra,
                           const std::vector<std::string>& quick_extra) {
    std::vector<std::string> a{"synth", "--config", cfg(d.synth), "--out", dir.string()};
    for (const auto* sets : {&d.synth_set, &extra})
      for (const auto& s : *sets) a.insert(a.end(), {"--set", s});
    if (o.quick)
      for (const auto& s : quick_extra) a.insert(a.end(), {"--set", s});
    return with_common(a);
  };
  stages.push_back({"synth", "synthetic egocentric recordings", synth_command(out / "synth", {}, d.quick_synth_set),
                    {out / "synth"}, {}});
  stages.push_back({"curate", "2 s standardized clips", with_common({"curate", "--config", cfg(d.curate), "--set",
                                                                      "curate.input=" + (out / "synth").string(),
                                                                      "--set", "out=" + clips.string()}),
                    {clips}, {"synth"}});
  // The benchmark's clips: recordings of other rooms than any the model or tokenizers saw, one
  // short recording per room so that its clips' errors are nearly independent (the val split's
  // few recordings give many correlated clips, and the paired intervals assume independence).
  const bool test_set = !d.test_synth_set.empty();
  const fs::path bench_clips = test_set ? out / "test_clips" : clips;
  const std::string bench_split = test_set ? "test" : "val";
  if (test_set) {
    stages.push_back({"synth_test", "held-out test recordings",
                      synth_command(out / "test_synth", d.test_synth_set, d.quick_test_synth_set),
                      {out / "test_synth"}, {}});
    stages.push_back({"curate_test", "their back-to-back 2 s clips (split test)",
                      with_common({"curate", "--config", cfg(d.curate), "--set",
                                   "curate.input=" + (out / "test_synth").string(), "--set", "out=" + bench_clips.string(),
                                   "--set", "curate.stride_s=2", "--set", "curate.val_fraction=0", "--set",
                                   "curate.test_fraction=1"}),
                      {bench_clips}, {"synth_test"}});
  }
  std::vector<std::string> tokenizer_outs;
  for (size_t m = 0; m < modalities.size(); ++m) {
    const int64_t n = steps(d.tokenizer_steps[m]);
    const std::string tok_out = (out / "tokenizers" / modalities[m]).string();
    tokenizer_outs.push_back(tok_out);
    stages.push_back({"tokenizer_" + modalities[m], fmt::format("{} tokenizer, {} steps", modalities[m], n),
                      with_common({"tokenizer", "train", "--resume", "--config", cfg(d.tokenizers[m]), "--set",
                                   "tokenizer.clips=" + clips.string(), "--set", "out=" + tok_out, "--set",
                                   fmt::format("train.steps={}", n), "--set",
                                   fmt::format("train.warmup_steps={}", std::max<int64_t>(1, n / 10)), "--set",
                                   "train.val_every=0", "--set",
                                   fmt::format("tokenizer.val_max_clips={}", d.tokenizer_train_val_clips), "--set",
                                   fmt::format("train.checkpoint_every={}", std::max<int64_t>(1, n / 2))}),
                      {tok_out}, {"curate"}});
    stages.push_back({"tokenizer_eval_" + modalities[m], modalities[m] + " quantization error (val)",
                      with_common({"tokenizer", "eval", "--config", cfg(d.tokenizers[m]), "--set", "out=" + tok_out,
                                   "--data", clips.string(), "--split", "val", "--max-clips",
                                   std::to_string(d.tokenizer_eval_clips)}),
                      {}, {"curate", "tokenizer_" + modalities[m]}});  // its table is its log
  }
  std::vector<std::string> tokenize_reads{"curate"};
  for (const auto& m : modalities) tokenize_reads.push_back("tokenizer_" + m);
  stages.push_back({"tokenize", "the token database",
                    with_common({"tokenize", "--config", cfg(d.tokenize), "--set", "tokenize.clips=" + clips.string(),
                                 "--set", "out=" + (out / "tokens").string(), "--set",
                                 fmt::format("tokenize.tokenizers=[{}]", join(tokenizer_outs, ","))}),
                    {out / "tokens"}, tokenize_reads});
  const int64_t pn = steps(d.pretrain_steps);
  const std::string run = (out / "pretrain").string();
  stages.push_back({"pretrain", fmt::format("EgoM2P pretraining, {} steps x {} samples", pn, d.pretrain_batch),
                    with_common({"train", "--resume", "--config", cfg(d.pretrain), "--set", "pretrain.tokens=" + (out / "tokens").string(),
                                 "--set", "out=" + run, "--set", fmt::format("train.steps={}", pn), "--set",
                                 fmt::format("train.batch_size={}", d.pretrain_batch), "--set", "pretrain.total_tokens=0",
                                 "--set", "pretrain.warmup_tokens=0", "--set",
                                 fmt::format("train.warmup_steps={}", std::max<int64_t>(1, pn / 10)), "--set",
                                 "train.val_every=0", "--set",
                                 fmt::format("train.checkpoint_every={}", std::max<int64_t>(1, pn / 4))},
                                d.pretrain_set),
                    {run}, {"tokenize"}});
  stages.push_back({"eval", "the benchmark tasks vs the baselines",
                    with_common({"eval", "--config", cfg(d.eval), "--set", "eval.checkpoint=" + run, "--set",
                                 "eval.clips=" + bench_clips.string(), "--set", "eval.split=" + bench_split, "--set",
                                 fmt::format("eval.max_clips={}", d.eval_clips), "--set",
                                 "eval.out=" + (out / "eval").string()},
                                d.eval_set),
                    {out / "eval"}, {"pretrain", test_set ? "curate_test" : "curate"}});
  const size_t predict_at = stages.size();  // the clip is known once curate has run
  for (const std::string& task : d.predict_tasks) {
    const size_t arrow = task.find("->");
    EGOM2P_CHECK(arrow != std::string::npos && arrow > 0 && arrow + 2 < task.size(), UsageError,
                 "{}: demo.predict_tasks: '{}': expected conditions->target, e.g. rgb->cam", file, task);
    const std::string c = task.substr(0, arrow), t = task.substr(arrow + 2);
    stages.push_back({"predict_" + c + "-" + t, c + " -> " + t + " on one clip",
                      {"predict", "--checkpoint", run, "--target", t, "--conditions", c, "--out",
                       (out / "predict" / (c + "-" + t)).string()},
                      {out / "predict" / (c + "-" + t)}, {"curate", "pretrain"}});
  }
  stages.push_back({"reconstruct", "4D reconstruction of that clip",
                    {"reconstruct", "--checkpoint", run, "--out", (out / "reconstruct").string()},
                    {out / "reconstruct"}, {"curate", "pretrain"}});

  fs::create_directories(out / "logs");
  fs::create_directories(out / ".demo");
  fmt::print("demo: {} stages into {}{}\n", stages.size() + 1, out.string(), o.quick ? " (--quick)" : "");
  DemoRun report;
  report.out = out.string();
  report.settings = config.dump();
  report.modalities = modalities;
  const auto t_all = std::chrono::steady_clock::now();
  std::set<std::string> ran;  // stages that ran in this invocation: the ones that read them cannot be reused
  for (size_t i = 0; i < stages.size(); ++i) {
    Stage& s = stages[i];
    if (i == predict_at) report.clip = pick_clip(clips);
    if (i >= predict_at) {  // predict / reconstruct take the clip
      s.args.insert(s.args.begin() + 1, {"--input", report.clip});
      s.args = with_common(s.args);
    }
    const fs::path done = out / ".demo" / (s.name + ".done");
    const fs::path recorded = out / ".demo" / (s.name + ".command");
    const std::string label = fmt::format("[{:>2}/{}] {:<22}", i + 1, stages.size() + 1, s.name);
    // A stage is reused when it finished with this very command line and no stage it reads ran
    // again. One that started with another command line (other settings, another --quick), or
    // whose inputs were just made again, starts from scratch: a training stage would otherwise
    // resume the other settings' checkpoint. One that was cut off with the same command line
    // runs again as it is, so a training stage continues from its last checkpoint.
    const std::string command = stage_fingerprint(s.args);
    const auto changed_input =
        std::find_if(s.reads.begin(), s.reads.end(), [&](const std::string& r) { return ran.count(r) > 0; });
    const bool inputs_changed = changed_input != s.reads.end();
    const bool started = fs::exists(recorded);
    const bool same_command = started && read_file_or_empty(recorded) == command;
    const bool finished = fs::exists(done);
    if (!inputs_changed && same_command && finished) {
      std::ifstream in(done);
      double seconds = 0;
      in >> seconds;
      report.stages.push_back({s.name, s.what, true, seconds});
      fmt::print("{} reused ({:.1f} s in an earlier run)\n", label, seconds);
      continue;
    }
    const std::string why = inputs_changed ? *changed_input + ", which it reads, ran again"
                            : started && !same_command ? "its command line or config differs from the earlier run's"
                            : !started && finished     ? "the earlier run did not record its command line"
                                                       : "";
    if (!why.empty()) {
      std::string removed;
      for (const auto& p : s.outputs)
        if (fs::exists(p)) {
          fs::remove_all(p);
          removed += (removed.empty() ? " (removed " : ", ") + p.string();
        }
      if (!removed.empty() || started || finished)
        fmt::print("{} {}: starting it from scratch{}\n", label, why, removed.empty() ? "" : removed + ")");
      fs::remove(done);
    }
    ran.insert(s.name);
    write_file_atomic(recorded, command);
    const fs::path log = out / "logs" / (s.name + ".log");
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_stage(binary, s.args, log, label);
    const double seconds = seconds_since(t0);
    if (::isatty(1)) std::printf("\r");
    if (code != 0) {
      std::string line = "egom2p";
      for (const auto& a : s.args) line += " " + a;
      throw DataError(fmt::format("demo stage '{}' failed (exit {}) after {:.1f} s; its log {} ends with:\n{}"
                                  "the command was: {}",
                                  s.name, code, seconds, log.string(), last_lines(log, 8), line));
    }
    write_file_atomic(done, fmt::format("{:.3f}\n", seconds));
    report.stages.push_back({s.name, s.what, false, seconds});
    fmt::print("{} done in {:.1f} s: {}\n", label, seconds, s.what);
  }
  const auto t0 = std::chrono::steady_clock::now();
  report.stages.push_back({"report", "report.md / report.html with the pictures", false, 0});
  report.stages.back().seconds = 0;
  const std::string md = write_demo_report(report);
  report.stages.back().seconds = seconds_since(t0);
  write_demo_report(report);  // again, with the report's own time in its table
  fmt::print("[{:>2}/{}] {:<22} done in {:.1f} s\n", stages.size() + 1, stages.size() + 1, "report",
             report.stages.back().seconds);
  fmt::print("demo: finished in {:.1f} s (this run); report: {} and {}\n", seconds_since(t_all), md,
             (out / "report.html").string());
}

}  // namespace

void add_cmd_demo(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "the whole pipeline on the synthetic data: synth, curate, tokenizers, tokenize, pretraining, "
              "evaluation, reconstruction, report");
  add_config_options(*cmd, o->config, false);
  cmd->add_flag("--quick", o->quick, "a shorter budget (demo.quick times every step budget, smaller data)");
  cmd->add_option("--out", o->out, "demo folder (default: the config's out; with --quick, it with _quick appended)");
  cmd->callback([&global, o] { run_demo(global, *o); });
}

}  // namespace egom2p::app
