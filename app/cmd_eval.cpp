// `egom2p eval --config configs/eval/<benchmark>.yaml [--set eval.checkpoint=RUN]`: the paper's
// benchmark tasks on a split, beside the baselines, as markdown tables plus JSON and CSV.
#include "app/cli_common.h"
#include "pipeline/eval_benchmark.h"
#include "pipeline/pretrained_model.h"

#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::app {
namespace {
namespace fs = std::filesystem;

void run_eval(const GlobalOptions& global, const ConfigOptions& options) {
  apply_global_options(global);
  const Config config = load_config(options.file, options.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  const auto& ec = config.section<EvalConfig>("eval");
  EGOM2P_CHECK(!ec.tasks.empty(), UsageError, "{}: {}", options.file, kNoEvalTasks);  // --config is required
  const PretrainedModel model = load_pretrained(ec.checkpoint, rc.device, parse_eval_tasks(ec.tasks).modalities);
  const auto seed = static_cast<uint64_t>(config.seed);
  const auto results = run_benchmark(ec, model, seed);
  const fs::path out = ec.out.empty() ? fs::path(model.run) / ("eval-" + ec.split) : fs::path(ec.out);
  fs::create_directories(out);
  const std::string tables = format_eval_tables(results);
  const std::string store = results.empty() ? "" : " of " + results.front().clip_store;
  write_file_atomic(out / "eval.md",
                    "# egom2p eval: " + ec.checkpoint + " on split " + ec.split + store + "\n\n" + tables);
  write_file_atomic(out / "eval.json", eval_results_json(results, ec, seed));
  write_file_atomic(out / "eval.csv", eval_results_csv(results));
  fmt::print("{}eval: tables, JSON and CSV in {}\n", tables, out.string());
}

}  // namespace

void add_cmd_eval(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<ConfigOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "benchmark tasks (eval.tasks, e.g. the paper's four in configs/eval/synth.yaml) against baselines");
  add_config_options(*cmd, *o, false);
  cmd->get_option("--config")->required();
  cmd->callback([&global, o] { run_eval(global, *o); });
}

}  // namespace egom2p::app
