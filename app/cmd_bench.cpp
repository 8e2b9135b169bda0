// `egom2p bench <stage>`: throughput numbers. `runtime` measures a training step under the runtime settings of the
// config, `curate` the video path of curation against the ffmpeg CLI, `synth` the synthetic generator, `tokenizer` a
// tokenizer's encode / decode throughput (video: fp32 against bf16, pipeline/bench_video_tokenizer.h).
#include "app/cli_common.h"
#include "pipeline/bench_tokenizer.h"
#include "pipeline/bench_video_tokenizer.h"

#include "data/curate_bench.h"
#include "data/synth/synth.h"
#include "data/synth/synth_bench.h"
#include "framework/config/config.h"
#include "framework/io/atomic_write.h"
#include "framework/modality/modality.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/runtime/runtime_bench.h"

#include <fmt/format.h>

#include <filesystem>

namespace egom2p::app {
namespace {

struct BenchRuntimeOptions {
  ConfigOptions config;
  RuntimeBenchOptions bench;
};

void run_runtime(const GlobalOptions& global, const BenchRuntimeOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  fmt::print("bench runtime: {}\n", describe_runtime());
  fmt::print("bench runtime: MLP step {} tokens x {} -> {} -> {}, {} timed steps after {} warm-up\n",
             o.bench.num_tokens, o.bench.dim, 4 * o.bench.dim, o.bench.dim, o.bench.num_steps, o.bench.num_warmup);
  for (const bool bf16 : {false, true}) {
    RuntimeBenchOptions b = o.bench;
    b.bf16_autocast = bf16;
    const RuntimeBenchResult r = bench_mlp_step(b);
    fmt::print("bench runtime: {:<13} {:8.1f} ms/step {:7.1f} GFLOP/s\n", bf16 ? "bf16 autocast" : "fp32",
               r.ms_per_step, r.gflops);
  }
}

struct BenchCurateOptions {
  ConfigOptions config;
  std::string modality;  // a video modality whose config has crf and preset
  data::CurateBenchOptions bench;
};

void run_curate(const GlobalOptions& global, BenchCurateOptions o) {
  apply_global_options(global);
  const std::string& name = o.modality;
  // The plugin encodes with the same settings that ffmpeg is given.
  o.config.overrides.push_back(fmt::format("modalities.{}.crf={}", name, o.bench.crf));
  o.config.overrides.push_back(fmt::format("modalities.{}.preset={}", name, o.bench.preset));
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const Modality& video = config.modality(name);
  const SignalShape format = video.signal();
  o.bench.work_dir = temporary_sibling(std::filesystem::temp_directory_path() / "egom2p-bench-curate").string();
  fmt::print(
      "bench curate: {}, clips {} frames {}x{} at {} FPS, H.264 crf {} preset {}, {} codec thread(s)\n",
      o.bench.input.empty() ? fmt::format("generated 640x480 30 FPS video, {} s", o.bench.seconds) : o.bench.input,
      format.num_frames, format.width, format.height, format.fps, o.bench.crf, o.bench.preset, o.bench.threads);
  const data::CurateBenchResult r = data::bench_curate(o.bench, video);
  fmt::print("bench curate: egom2p {:8.1f} source frames/s ({} frames -> {} clips, {:.2f} s)\n", r.egom2p_fps(),
             r.source_frames, r.clips, r.egom2p_s);
  if (r.ffmpeg_s <= 0) {
    fmt::print("bench curate: ffmpeg  unavailable: {}\n", r.ffmpeg_error);
    return;
  }
  fmt::print("bench curate: ffmpeg  {:8.1f} source frames/s (same decode + 8 FPS + scale/crop + encode, {:.2f} s)\n",
             r.ffmpeg_fps(), r.ffmpeg_s);
  fmt::print("bench curate: ratio egom2p / ffmpeg = {:.2f}\n", r.egom2p_fps() / r.ffmpeg_fps());
}

struct BenchSynthOptions {
  ConfigOptions config;
  int64_t recordings = 4;
  double seconds = 10;
};

void run_synth(const GlobalOptions& global, const BenchSynthOptions& o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  const RunContext rc = init_runtime(config.runtime, config.seed, config.out);
  data::synth::SynthConfig synth = config.section<data::synth::SynthConfig>("synth");
  synth.full.recordings = o.recordings;
  synth.full.seconds = o.seconds;
  synth.nogaze.recordings = synth.nodepth.recordings = synth.noisy.recordings = 0;
  synth.resume = false;
  const int64_t workers = synth.workers > 0 ? synth.workers : rc.num_threads;
  fmt::print("bench synth: {} recordings x {} s at {}x{} {} FPS, {} worker(s)\n", o.recordings, o.seconds, synth.width,
             synth.height, synth.fps, workers);
  const data::synth::SynthBenchResult r = data::synth::bench_synth(synth, static_cast<uint64_t>(config.seed), workers);
  fmt::print("bench synth: render  {:8.0f} frames/s on one thread ({:.2f} ms/frame)\n",
             static_cast<double>(r.rendered) / r.render_s, 1e3 * r.render_s / static_cast<double>(r.rendered));
  const data::synth::SynthSummary& s = r.total;
  fmt::print(
      "bench synth: total   {:8.0f} frames/s, {:.2f} recordings/s ({} frames rendered, encoded, written in {:.2f} s)\n",
      s.frames / s.seconds, s.recordings_written / s.seconds, s.frames, s.seconds);
}

struct BenchTokenizerOptions {
  ConfigOptions config;
  std::string modality;
  int64_t batch = 0;    // 0: 256 stream clips or 1 video clip
  int64_t repeats = 0;  // 0: 5 for streams, 2 for video
  VideoTokenizerBenchOptions video;
};

void run_tokenizer(const GlobalOptions& global, BenchTokenizerOptions o) {
  apply_global_options(global);
  Config config = load_config(o.config.file, o.config.overrides);
  init_runtime(config.runtime, config.seed, config.out);
  const Modality& modality = config.modality(o.modality);
  if (modality.kind() == ModalityKind::kVideo) {
    o.video.modality = o.modality;
    o.video.batch = o.batch > 0 ? o.batch : 1;
    o.video.repeats = o.repeats > 0 ? o.repeats : 2;
    bench_video_tokenizer(o.config.file, o.config.overrides, o.video);
    return;
  }
  const pipeline::TokenizerThroughput r =
      pipeline::time_sequence_tokenizer(modality, o.batch > 0 ? o.batch : 256, o.repeats > 0 ? o.repeats : 5);
  fmt::print("bench tokenizer: {} (profile {}, {} parameters, {} tokens of {} codes), batch {}, {}\n", o.modality,
             config.profile, r.parameters, modality.layout().num_tokens(), r.codebook, r.batch, describe_runtime());
  fmt::print("bench tokenizer: encode {:9.0f} clips/s, decode {:9.0f} clips/s\n", r.clips() / r.encode_s,
             r.clips() / r.decode_s);
}

}  // namespace

void add_cmd_bench(CLI::App& app, GlobalOptions& global) {
  CLI::App* bench = app.add_subcommand("bench", "throughput and latency numbers of a stage");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchRuntimeOptions>();
  CLI::App* runtime =
      bench->add_subcommand("runtime", "an MLP training step in fp32 and bf16 under the config's runtime settings");
  add_config_options(*runtime, o->config, /*file_required=*/false);
  runtime->add_option("--tokens", o->bench.num_tokens, "rows per step")->check(positive_number());
  runtime->add_option("--dim", o->bench.dim, "model width")->check(positive_number());
  runtime->add_option("--steps", o->bench.num_steps, "timed steps")->check(positive_number());
  runtime->callback([&global, o] { run_runtime(global, *o); });

  auto c = std::make_shared<BenchCurateOptions>();
  CLI::App* curate = bench->add_subcommand(
      "curate", "frames/s of decode + resize + encode into clips, against the ffmpeg CLI on the same input");
  add_config_options(*curate, c->config, /*file_required=*/false);
  curate
      ->add_option("--modality", c->modality,
                   "the video modality whose curation is timed; its config gives ffmpeg's crf and preset (rgb)")
      ->required();
  curate->add_option("--input", c->bench.input, "video file (default: a generated 640x480 30 FPS video)");
  curate->add_option("--seconds", c->bench.seconds, "length of the generated video")->check(positive_number());
  curate->add_option("--threads", c->bench.threads, "codec threads, both sides")->check(positive_number());
  curate->add_option("--crf", c->bench.crf, "H.264 quality, both sides")->check(CLI::Range(0, 51));
  curate->add_option("--preset", c->bench.preset, "x264 preset, both sides");
  curate->add_option("--ffmpeg", c->bench.ffmpeg, "the ffmpeg executable");
  curate->callback([&global, c] { run_curate(global, *c); });

  auto y = std::make_shared<BenchSynthOptions>();
  CLI::App* synth = bench->add_subcommand("synth", "recordings/s and frames/s of the synthetic generator");
  add_config_options(*synth, y->config, /*file_required=*/false);
  synth->add_option("--recordings", y->recordings, "recordings to generate")->check(positive_number());
  synth->add_option("--seconds", y->seconds, "seconds per recording")->check(CLI::Range(2.0, 600.0));
  synth->callback([&global, y] { run_synth(global, *y); });

  auto k = std::make_shared<BenchTokenizerOptions>();
  CLI::App* tokenizer = bench->add_subcommand(
      "tokenizer",
      "encode and decode clips/s of a tokenizer; video: fp32 and bf16, peak memory, bf16's distance to fp32");
  add_config_options(*tokenizer, k->config, /*file_required=*/false);
  tokenizer->add_option("--modality", k->modality, "a registered modality: cam, gaze, rgb, depth, or a plugin's")
      ->required();
  tokenizer->add_option("--batch", k->batch, "clips per call (default 256 stream clips, 1 video clip)")
      ->check(positive_number());
  tokenizer->add_option("--input", k->video.input, "video: footage to encode (default: a random clip)");
  tokenizer->add_option("--tokenizer", k->video.tokenizer,
                        "video: a tokenizer folder (import cosmos, tokenizer train) instead of the config's network "
                        "with random weights");
  tokenizer->add_option("--precision", k->video.precision, "video: fp32, bf16, or both")
      ->check(CLI::IsMember({"fp32", "bf16", "both"}));
  tokenizer->add_option("--repeats", k->repeats, "timed calls")->check(positive_number());
  tokenizer->callback([&global, k] { run_tokenizer(global, *k); });

  add_bench_tokens(*bench, global);
  add_bench_train(*bench, global);
  add_bench_predict(*bench, global);
}

}  // namespace egom2p::app
