// `egom2p bench predict --checkpoint RUN`: latency of any-to-any inference per 2 s clip (batch 1,
// warm), for each benchmark task, against the number of decoding steps, with and without
// classifier-free guidance: the conditioning modality's tokenization, the model's decoding, the
// target's detokenization, and their sum. The clip comes from the run's clip store.
#include "app/cli_common.h"
#include "pipeline/eval_benchmark.h"
#include "pipeline/pretrained_model.h"

#include "framework/clips/clip_store.h"
#include "framework/config/config.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/util/text_util.h"
#include "models/egom2p_generator.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BenchPredictOptions {
  ConfigOptions config;
  std::string checkpoint, clips, split = "val";
  std::vector<std::string> tasks{"rgb->cam", "rgb->gaze", "rgb->depth", "depth->rgb"};
  int64_t repeats = 3;
};

/// The first clip of the split that has every modality in `needs`.
Clip first_clip(const ClipStore& store, const std::string& split, const std::vector<std::string>& needs) {
  for (const std::string& ds : store.datasets()) {
    if (!fs::is_directory(store.root() / ds / split)) continue;
    for (const std::string& id : store.clip_ids(ds, split)) {
      Clip c = store.open(ds, split, id);
      if (std::all_of(needs.begin(), needs.end(), [&](const std::string& m) { return c.has(m); })) return c;
    }
  }
  throw DataError(fmt::format("{}: no clip of split '{}' has {}", store.root().string(), split, join(needs, ", ")));
}

void run_bench_predict(const GlobalOptions& global, const BenchPredictOptions& o) {
  apply_global_options(global);
  const Config config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, "");
  std::vector<EvalTask> tasks;
  std::vector<std::string> needed;
  for (const auto& spec : o.tasks) {
    tasks.push_back(parse_eval_task(spec));
    needed.insert(needed.end(), tasks.back().conditions.begin(), tasks.back().conditions.end());
    needed.push_back(tasks.back().target);
  }
  const PretrainedModel pm = load_pretrained(o.checkpoint, rc.device, needed);
  const ClipStore store(o.clips.empty() ? pm.manifest.source : o.clips);
  models::Generator generator(pm.model);
  torch::NoGradGuard no_grad;
  fmt::print("bench predict: {} on {} thread(s), {}; one 2 s clip per call, best of {}\n", o.checkpoint, rc.num_threads,
             rc.device.str(), o.repeats);
  fmt::print("{:<12} {:>6} {:>5} {:>11} {:>9} {:>12} {:>9}\n", "task", "steps", "cfg", "tokenize_s", "model_s",
             "detokenize_s", "total_s");
  for (const EvalTask& task : tasks) {
    std::vector<std::string> needs = task.conditions;
    needs.push_back(task.target);
    const Clip clip = first_clip(store, o.split, needs);
    const int64_t target = pm.modality_index(task.target);
    const Modality& tm = pm.modality(target);
    std::vector<std::pair<int64_t, ClipSignal>> inputs;
    for (const auto& name : task.conditions) {
      const int64_t m = pm.modality_index(name);
      inputs.emplace_back(m, pm.modality(m).read(clip));
    }
    const int64_t n = pm.model->modalities()[static_cast<size_t>(target)].posemb.size(0);
    std::vector<int64_t> step_counts =
        tm.kind() == ModalityKind::kSequence ? std::vector<int64_t>{1, 2, 5, 10} : std::vector<int64_t>{1, 3, 6, 12};
    double one_step = 0, most_steps = 0;
    int64_t most = 0;
    for (const double cfg : {2.0, 1.0})
      for (const int64_t steps : step_counts) {
        if (steps > n) continue;
        double best_tok = 1e30, best_model = 1e30, best_detok = 1e30, best_total = 1e30;
        for (int64_t r = 0; r <= o.repeats; ++r) {  // r = 0 warms up
          const auto t0 = Clock::now();
          models::ClipTokens conditions(static_cast<size_t>(pm.num_modalities()));
          for (const auto& [m, s] : inputs) conditions[static_cast<size_t>(m)] = pm.encode_clip(m, s);
          const double tok = seconds_since(t0);
          models::GenerationOptions g;
          g.steps = steps, g.cfg = cfg;
          const auto t1 = Clock::now();
          const at::Tensor codes = generator.generate({conditions}, target, g);
          const double model = seconds_since(t1);
          const auto t2 = Clock::now();
          const at::Tensor out = pm.tokenizer(target).decode(codes.to(rc.device)).cpu();
          const double detok = seconds_since(t2);
          if (r == 0) continue;
          best_tok = std::min(best_tok, tok), best_model = std::min(best_model, model);
          best_detok = std::min(best_detok, detok), best_total = std::min(best_total, tok + model + detok);
        }
        fmt::print("{:<12} {:>6} {:>5g} {:>11.4f} {:>9.4f} {:>12.4f} {:>9.4f}\n", task.name, steps, cfg, best_tok,
                   best_model, best_detok, best_total);
        if (cfg == 2.0 && steps == 1) one_step = best_total;
        if (cfg == 2.0 && steps > most) most = steps, most_steps = best_total;
      }
    if (one_step > 0 && most > 1)
      fmt::print("bench predict: {}: 1 step is {:.1f}x faster than {} steps (cfg 2)\n", task.name,
                 most_steps / one_step, most);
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
  cmd->add_option("--tasks", o->tasks, "conditions->target tasks")->delimiter(',');
  cmd->add_option("--repeats", o->repeats, "timed calls per setting (after one warm-up)")->check(positive_number());
  cmd->callback([&global, o] { run_bench_predict(global, *o); });
}

}  // namespace egom2p::app
