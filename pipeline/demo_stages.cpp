#include "pipeline/demo_stages.h"

#include "framework/clips/clip_store.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/util/text_util.h"
#include "pipeline/tokenizer_setup.h"

#include <fmt/format.h>

#include <algorithm>

namespace egom2p::pipeline {
namespace fs = std::filesystem;

EGOM2P_REGISTER_CONFIG_SECTION(DemoConfig, "demo", "the stages of egom2p demo");

fs::path quick_folder(const std::string& out) {
  fs::path p = fs::path(out).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // a trailing slash
  return p.parent_path() / (p.filename().string() + "_quick");
}

namespace {

// Builds the stage list group by group; every command line gets demo.stage_set after its own.
class DemoPlanner {
 public:
  DemoPlanner(const DemoConfig& d, const std::string& file, bool quick, const fs::path& out)
      : d_(d), file_(file), quick_(quick), out_(out), here_(fs::absolute(file).parent_path()) {}

  DemoPlan plan() {
    EGOM2P_CHECK(!d_.tokenizers.empty(), UsageError, "{}: demo.tokenizers: empty; list a tokenizer config per modality",
                 file_);
    for (const std::string& t : d_.tokenizers) {
      const std::string m = tokenizer_modality(load_tokenizer_config(cfg(t))).name();
      EGOM2P_CHECK(std::count(plan_.modalities.begin(), plan_.modalities.end(), m) == 0, UsageError,
                   "{}: demo.tokenizers: two tokenizers of {} ({})", file_, m, t);
      plan_.modalities.push_back(m);
    }
    plan_.clips = out_ / "clips";
    plan_.stage_set = d_.stage_set;
    data_stages();
    tokenizer_stages();
    model_stages();
    clip_stages();
    return plan_;
  }

 private:
  // A config path of the demo config, relative to its folder.
  std::string cfg(const std::string& p) const {
    return fs::path(p).is_absolute() ? p : (here_ / p).lexically_normal().string();
  }
  int64_t steps(int64_t n) const {
    return std::max<int64_t>(1, quick_ ? static_cast<int64_t>(static_cast<double>(n) * d_.quick) : n);
  }
  std::vector<std::string> with_common(std::vector<std::string> args, const std::vector<std::string>& own = {}) const {
    for (const auto* sets : {&d_.stage_set, &own})
      for (const auto& s : *sets) args.insert(args.end(), {"--set", s});
    return args;
  }
  void add(DemoStage stage) { plan_.stages.push_back(std::move(stage)); }

  // `egom2p synth` into `dir` with synth_set, then `extra` (the test recordings'), then the
  // matching --quick overrides.
  std::vector<std::string> synth_command(const fs::path& dir, const std::vector<std::string>& extra,
                                         const std::vector<std::string>& quick_extra) const {
    std::vector<std::string> a{"synth", "--config", cfg(d_.synth), "--out", dir.string()};
    for (const auto* sets : {&d_.synth_set, &extra})
      for (const auto& s : *sets) a.insert(a.end(), {"--set", s});
    if (quick_)
      for (const auto& s : quick_extra) a.insert(a.end(), {"--set", s});
    return with_common(a);
  }

  // Synthetic recordings and their clips; with demo.test_synth_set, held-out test rooms too: one
  // short recording per room, so that the benchmark's clips are nearly independent.
  void data_stages() {
    const std::string clips = plan_.clips.string();
    add({"synth",
         "synthetic egocentric recordings",
         synth_command(out_ / "synth", {}, d_.quick_synth_set),
         {out_ / "synth"},
         {}});
    add({"curate",
         "2 s standardized clips",
         with_common({"curate", "--config", cfg(d_.curate), "--set", "curate.input=" + (out_ / "synth").string(),
                      "--set", "out=" + clips}),
         {plan_.clips},
         {"synth"}});
    if (!test_set()) return;
    add({"synth_test",
         "held-out test recordings",
         synth_command(out_ / "test_synth", d_.test_synth_set, d_.quick_test_synth_set),
         {out_ / "test_synth"},
         {}});
    add({"curate_test",
         "their back-to-back 2 s clips (split test)",
         with_common({"curate", "--config", cfg(d_.curate), "--set", "curate.input=" + (out_ / "test_synth").string(),
                      "--set", "out=" + bench_clips().string(), "--set", "curate.stride_s=2", "--set",
                      "curate.val_fraction=0", "--set", "curate.test_fraction=1"}),
         {bench_clips()},
         {"synth_test"}});
  }

  // Each modality's tokenizer, trained on the clips, and its quantization error on the val split.
  void tokenizer_stages() {
    const std::string clips = plan_.clips.string();
    for (size_t m = 0; m < plan_.modalities.size(); ++m) {
      const std::string& name = plan_.modalities[m];
      const int64_t n = steps(d_.tokenizer_steps[m]);
      const std::string out = tokenizer_out(name);
      add({"tokenizer_" + name,
           fmt::format("{} tokenizer, {} steps", name, n),
           with_common({"tokenizer", "train", "--resume", "--config", cfg(d_.tokenizers[m]), "--set",
                        "tokenizer.clips=" + clips, "--set", "out=" + out, "--set", fmt::format("train.steps={}", n),
                        "--set", fmt::format("train.warmup_steps={}", std::max<int64_t>(1, n / 10)), "--set",
                        "train.val_every=0", "--set",
                        fmt::format("tokenizer.val_max_clips={}", d_.tokenizer_train_val_clips), "--set",
                        fmt::format("train.checkpoint_every={}", std::max<int64_t>(1, n / 2))}),
           {out},
           {"curate"}});
      add({"tokenizer_eval_" + name,
           name + " quantization error (val)",
           with_common({"tokenizer", "eval", "--config", cfg(d_.tokenizers[m]), "--set", "out=" + out, "--data", clips,
                        "--split", "val", "--max-clips", std::to_string(d_.tokenizer_eval_clips)}),
           {},
           {"curate", "tokenizer_" + name}});  // its table is its log
    }
  }

  // The token database, pretraining and the benchmark.
  void model_stages() {
    std::vector<std::string> outs, reads{"curate"};
    for (const auto& m : plan_.modalities) {
      outs.push_back(tokenizer_out(m));
      reads.push_back("tokenizer_" + m);
    }
    add({"tokenize",
         "the token database",
         with_common({"tokenize", "--config", cfg(d_.tokenize), "--set", "tokenize.clips=" + plan_.clips.string(),
                      "--set", "out=" + (out_ / "tokens").string(), "--set",
                      fmt::format("tokenize.tokenizers=[{}]", join(outs, ","))}),
         {out_ / "tokens"},
         reads});
    const int64_t pn = steps(d_.pretrain_steps);
    add({"pretrain",
         fmt::format("EgoM2P pretraining, {} steps x {} samples", pn, d_.pretrain_batch),
         with_common({"train",    "--resume",
                      "--config", cfg(d_.pretrain),
                      "--set",    "pretrain.tokens=" + (out_ / "tokens").string(),
                      "--set",    "out=" + run(),
                      "--set",    fmt::format("train.steps={}", pn),
                      "--set",    fmt::format("train.batch_size={}", d_.pretrain_batch),
                      "--set",    "pretrain.total_tokens=0",
                      "--set",    "pretrain.warmup_tokens=0",
                      "--set",    fmt::format("train.warmup_steps={}", std::max<int64_t>(1, pn / 10)),
                      "--set",    "train.val_every=0",
                      "--set",    fmt::format("train.checkpoint_every={}", std::max<int64_t>(1, pn / 4))},
                     d_.pretrain_set),
         {run()},
         {"tokenize"}});
    add({"eval",
         "the benchmark tasks vs the baselines",
         with_common({"eval", "--config", cfg(d_.eval), "--set", "eval.checkpoint=" + run(), "--set",
                      "eval.clips=" + bench_clips().string(), "--set",
                      std::string("eval.split=") + (test_set() ? "test" : "val"), "--set",
                      fmt::format("eval.max_clips={}", d_.eval_clips), "--set", "eval.out=" + (out_ / "eval").string()},
                     d_.eval_set),
         {out_ / "eval"},
         {"pretrain", test_set() ? "curate_test" : "curate"}});
  }

  // The predictions and the 4D reconstruction of one clip (given once curation has run).
  void clip_stages() {
    for (const std::string& task : d_.predict_tasks) {
      const size_t arrow = task.find("->");
      EGOM2P_CHECK(arrow != std::string::npos && arrow > 0 && arrow + 2 < task.size(), UsageError,
                   "{}: demo.predict_tasks: '{}': expected conditions->target, e.g. rgb->cam", file_, task);
      const std::string c = task.substr(0, arrow), t = task.substr(arrow + 2);
      for (const std::string& m : {c, t})
        EGOM2P_CHECK(
            std::count(plan_.modalities.begin(), plan_.modalities.end(), m) > 0, UsageError,
            "{}: demo.predict_tasks: '{}' names {}, which no tokenizer of demo.tokenizers codes (they code: {})", file_,
            task, m, join(plan_.modalities, ", "));
      const fs::path dir = out_ / "predict" / (c + "-" + t);
      add({"predict_" + c + "-" + t,
           c + " -> " + t + " on one clip",
           {"predict", "--checkpoint", run(), "--target", t, "--conditions", c, "--out", dir.string()},
           {dir},
           {"curate", "pretrain"},
           true});
    }
    add({"reconstruct",
         "4D reconstruction of that clip",
         {"reconstruct", "--checkpoint", run(), "--out", (out_ / "reconstruct").string()},
         {out_ / "reconstruct"},
         {"curate", "pretrain"},
         true});
  }

  bool test_set() const { return !d_.test_synth_set.empty(); }
  fs::path bench_clips() const { return test_set() ? out_ / "test_clips" : plan_.clips; }
  std::string tokenizer_out(const std::string& modality) const { return (out_ / "tokenizers" / modality).string(); }
  std::string run() const { return (out_ / "pretrain").string(); }

  const DemoConfig& d_;
  std::string file_;
  bool quick_;
  fs::path out_, here_;
  DemoPlan plan_;
};

}  // namespace

DemoPlan plan_demo(const Config& config, const std::string& file, bool quick, const fs::path& out) {
  return DemoPlanner(config.section<DemoConfig>("demo"), file, quick, out).plan();
}

std::string pick_report_clip(const fs::path& clips, const std::vector<std::string>& modalities) {
  const ClipStore store(clips);
  for (const std::string& dataset : store.datasets())
    for (const std::string& id : store.clip_ids(dataset, "val")) {
      const Clip clip = store.open(dataset, "val", id);
      if (std::all_of(modalities.begin(), modalities.end(), [&](const std::string& m) { return clip.has(m); }))
        return clip.dir().string();
    }
  throw DataError(fmt::format("{}: no validation clip with every modality ({}) to predict on", clips.string(),
                              fmt::join(modalities, ", ")));
}

}  // namespace egom2p::pipeline
