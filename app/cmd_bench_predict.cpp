// `egom2p bench predict --checkpoint RUN`: latency of any-to-any inference per 2 s clip (batch 1,
// warm), for each benchmark task, against the number of decoding steps, with and without
// classifier-free guidance: the conditioning modality's tokenization, the model's decoding, the
// target's detokenization, and their sum. The clip comes from the run's clip store.
#include "app/cli_common.h"
#include "pipeline/bench_predict.h"

#include "framework/config/config.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct BenchPredictOptions {
  ConfigOptions config;
  std::string checkpoint, clips, split = "val";
  std::vector<std::string> tasks;  // empty: the config's eval.tasks
  int64_t repeats = 3;
};

void print_task(const std::string& task, const std::vector<pipeline::PredictTiming>& rows) {
  double one_step = 0, most_steps = 0;
  int64_t most = 0;
  for (const pipeline::PredictTiming& t : rows) {
    fmt::print("{:<12} {:>6} {:>5g} {:>11.4f} {:>9.4f} {:>12.4f} {:>9.4f}\n", task, t.steps, t.cfg, t.tokenize_s,
               t.model_s, t.detokenize_s, t.total_s);
    if (t.cfg == 2.0 && t.steps == 1) one_step = t.total_s;
    if (t.cfg == 2.0 && t.steps > most) most = t.steps, most_steps = t.total_s;
  }
  if (one_step > 0 && most > 1)
    fmt::print("bench predict: {}: 1 step is {:.1f}x faster than {} steps (cfg 2)\n", task, most_steps / one_step,
               most);
}

void run_bench_predict(const GlobalOptions& global, const BenchPredictOptions& o) {
  apply_global_options(global);
  const Config config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, "");
  const std::vector<std::string> specs = o.tasks.empty() ? config.section<EvalConfig>("eval").tasks : o.tasks;
  EGOM2P_CHECK(!specs.empty(), UsageError, "bench predict: no task: give --tasks, or a config with eval.tasks");
  const EvalTaskList tasks = parse_eval_tasks(specs);
  const PretrainedModel pm = load_pretrained(o.checkpoint, rc.device, tasks.modalities);
  const ClipStore store(o.clips.empty() ? pm.manifest.source : o.clips);
  fmt::print("bench predict: {} on {} thread(s), {}; one 2 s clip per call, best of {}\n", o.checkpoint, rc.num_threads,
             rc.device.str(), o.repeats);
  fmt::print("{:<12} {:>6} {:>5} {:>11} {:>9} {:>12} {:>9}\n", "task", "steps", "cfg", "tokenize_s", "model_s",
             "detokenize_s", "total_s");
  for (const EvalTask& task : tasks.tasks) {
    std::vector<std::string> needs = task.conditions;
    needs.push_back(task.target);
    const Clip clip = pipeline::first_clip_with(store, o.split, needs);
    print_task(task.name, pipeline::time_prediction(pm, clip, task, o.repeats, rc.device));
  }
}

}  // namespace

void add_bench_predict(CLI::App& bench, GlobalOptions& global) {
  auto o = std::make_shared<BenchPredictOptions>();
  CLI::App* cmd =
      bench.add_subcommand("predict", "inference latency per clip and task vs decoding steps, with and without CFG");
  add_config_options(*cmd, o->config, false);
  cmd->add_option("--checkpoint", o->checkpoint, "pretraining run folder (config.yaml + model.pt)")->required();
  cmd->add_option("--clips", o->clips, "clip store (default: the token database's source)");
  cmd->add_option("--split", o->split, "clip-store split");
  cmd->add_option("--tasks", o->tasks, "conditions->target tasks (default: the config's eval.tasks)")->delimiter(',');
  cmd->add_option("--repeats", o->repeats, "timed calls per setting (after one warm-up)")->check(positive_number());
  cmd->callback([&global, o] { run_bench_predict(global, *o); });
}

}  // namespace egom2p::app
