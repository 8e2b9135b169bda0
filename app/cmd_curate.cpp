// `egom2p curate --config configs/curate/<name>.yaml`: recordings -> standardized clips.
#include "app/cli_common.h"

#include "data/curate_run.h"
#include "framework/config/config.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

namespace egom2p::app {
namespace {

struct CurateOptions {
  ConfigOptions config;
  bool fail_fast = false;
};

void run_curate(const GlobalOptions& global, const CurateOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  const auto& curate = config.section<data::CurateConfig>("curate");

  std::vector<const Modality*> modalities;
  for (const auto& m : config.modalities()) modalities.push_back(m.get());
  data::CurateRunOptions run;
  run.out_root = config.out;
  run.seed = static_cast<uint64_t>(config.seed);
  run.workers = curate.workers > 0 ? curate.workers : rc.num_threads;
  run.fail_fast = o.fail_fast;
  int64_t failed = 0, total = 0;
  for (const data::CurateSummary& s : data::curate_all(curate, modalities, run)) {
    fmt::print("curate: {}: {} recordings, {} failed; {} clips written, {} already complete\n", s.dataset,
               s.recordings.size(), s.failed, s.clips_written, s.clips_existing);
    for (const auto& r : s.recordings)
      if (r.failed()) fmt::print("curate: skipped {}: {}\n", r.recording, r.error);
    fmt::print("curate: summary in {}\n", s.summary_path);
    failed += s.failed;
    total += static_cast<int64_t>(s.recordings.size());
  }
  EGOM2P_CHECK(failed == 0, DataError, "{} of {} recordings failed (see the summaries above)", failed, total);
}

}  // namespace

void add_cmd_curate(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<CurateOptions>();
  CLI::App* cmd = app.add_subcommand("curate", "recordings of a dataset layout -> standardized 2 s clips");
  add_config_options(*cmd, o->config, /*file_required=*/false);
  cmd->get_option("--config")->required();
  cmd->add_flag("--fail-fast", o->fail_fast, "stop at the first failing recording");
  cmd->callback([&global, o] { run_curate(global, *o); });
}

}  // namespace egom2p::app
