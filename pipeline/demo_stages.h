#pragma once
// The stages of `egom2p demo`: each one run of this executable with the stage's command line, so
// that it is exactly what a user would type. The plan is built from the `demo:` config section;
// design.md §1 lists the stages.

#include "framework/config/config.h"
#include "framework/config/config_visitor.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace egom2p::pipeline {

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
  double quick = 0.25;                       // --quick: every step budget times this
  std::vector<std::string> synth_set;        // --set overrides of the synth stage
  std::vector<std::string> quick_synth_set;  // ... and with --quick (smaller data)
  // Held-out test recordings (after synth_set): when set, a second synth + curate makes them, and
  // the benchmark runs on them instead of the validation split.
  std::vector<std::string> test_synth_set;
  std::vector<std::string> quick_test_synth_set;  // ... and with --quick
  std::vector<std::string> stage_set;             // --set overrides of every stage (e.g. runtime.threads=2)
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
    v.key("eval_clips", eval_clips, "benchmark clips per task (of the test recordings, else of the val split)")
        .positive();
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
    v.key("predict_tasks", predict_tasks,
          "conditions->target tasks that egom2p predict shows on one clip, e.g. [rgb->cam]");
    if (v.reading() && tokenizer_steps.size() != tokenizers.size())
      v.fail("tokenizer_steps",
             fmt::format("{} step budgets for {} tokenizers", tokenizer_steps.size(), tokenizers.size()));
  }
};

struct DemoStage {
  std::string name, what;
  std::vector<std::string> args;               // of the egom2p executable
  std::vector<std::filesystem::path> outputs;  // what it writes: removed before it is redone with other settings
  std::vector<std::string> reads;              // the earlier stages whose outputs it reads
  bool takes_clip = false;                     // predict / reconstruct: given --input <the demo's clip>
};

struct DemoPlan {
  std::vector<DemoStage> stages;
  std::vector<std::string> modalities;  // of the tokenizers, in their order
  std::filesystem::path clips;          // the training clip store
  std::vector<std::string> stage_set;   // what every stage is also given (demo.stage_set)
};

/// The stages for the demo config `file` (paths in it relative to its folder), into `out`.
/// UsageError naming the file and key for an empty tokenizer list or a malformed predict task.
DemoPlan plan_demo(const Config& config, const std::string& file, bool quick, const std::filesystem::path& out);

/// The clip the report pictures: the first validation clip of the first dataset of the store
/// that has every modality of the demo (DataError naming the store when none has).
std::string pick_report_clip(const std::filesystem::path& clips, const std::vector<std::string>& modalities);

/// `--quick`'s default folder: the config's `out` with `_quick` appended (runs/demo -> runs/demo_quick).
std::filesystem::path quick_folder(const std::string& out);

}  // namespace egom2p::pipeline
