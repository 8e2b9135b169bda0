#include "data/synth/synth_bench.h"

#include "data/synth/render.h"
#include "framework/io/atomic_write.h"
#include "framework/runtime/runtime.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

namespace egom2p::data::synth {

SynthBenchResult bench_synth(const SynthConfig& config, uint64_t seed, int64_t workers, int64_t frames) {
  SynthBenchResult r;
  const auto jobs = plan_jobs(config, seed);
  const Scene scene = scene_of(jobs.at(0));
  const Motion motion = motion_of(jobs.at(0), scene, config);
  const PinholeIntrinsics k = intrinsics_of(config);
  r.rendered = std::min<int64_t>(frames, static_cast<int64_t>(motion.world_from_cam.size()));
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < r.rendered; ++i) render(scene, motion.world_from_cam[static_cast<size_t>(i)], k);
  r.render_s = seconds_since(t0);
  const std::string out = temporary_sibling(std::filesystem::temp_directory_path() / "egom2p-bench-synth").string();
  r.total = synthesize(config, seed, out, workers, false);
  std::error_code ec;
  std::filesystem::remove_all(out, ec);
  return r;
}

}  // namespace egom2p::data::synth
