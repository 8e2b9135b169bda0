// `egom2p synth --config configs/synth/default.yaml [--out DIR]`: synthetic recordings in the
// generic layout (design.md §4.3); `--preview DIR` writes example frames instead.
#include "app/cli_common.h"

#include "data/synth/synth.h"
#include "framework/config/config.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::app {
namespace {

struct SynthOptions {
  ConfigOptions config;
  std::string out;
  std::string preview;
};

void run_synth(const GlobalOptions& global, SynthOptions o) {
  apply_global_options(global);
  if (!o.out.empty()) o.config.overrides.push_back("out=" + o.out);
  Config config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  const auto& synth = config.section<data::synth::SynthConfig>("synth");
  if (!o.preview.empty()) {
    const auto jobs = data::synth::plan_jobs(synth, static_cast<uint64_t>(config.seed));
    EGOM2P_CHECK(!jobs.empty(), UsageError, "synth: every variant has 0 recordings");
    std::filesystem::create_directories(o.preview);
    const std::pair<size_t, int64_t> picks[] = {{0, 45}, {jobs.size() > 1 ? 1 : 0, 400}};
    for (size_t p = 0; p < 2; ++p) {
      const std::string path = fmt::format("{}/synth_frame_{}.png", o.preview, p + 1);
      data::synth::write_preview(jobs[picks[p].first], synth, picks[p].second, path);
      fmt::print("synth: preview {}\n", path);
    }
    return;
  }
  const int64_t workers = synth.workers > 0 ? synth.workers : rc.num_threads;
  const data::synth::SynthSummary s =
      data::synth::synthesize(synth, static_cast<uint64_t>(config.seed), config.out, workers, /*progress=*/true);
  fmt::print("synth: {} recordings written, {} already complete, {} frames in {:.1f} s ({:.0f} frames/s) -> {}\n",
             s.recordings_written, s.recordings_existing, s.frames, s.seconds, s.frames / std::max(1e-9, s.seconds),
             config.out);
}

}  // namespace

void add_cmd_synth(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd =
      app.add_subcommand("synth", "synthetic egocentric recordings (generic layout) for the demo and tests");
  add_config_options(*cmd, o->config, /*file_required=*/false);
  cmd->get_option("--config")->required();
  cmd->add_option("--out", o->out, "output folder (overrides the config's `out`)");
  cmd->add_option("--preview", o->preview, "write two example frames (RGB | depth, gaze marked) here instead");
  cmd->callback([&global, o] { run_synth(global, *o); });
}

}  // namespace egom2p::app
