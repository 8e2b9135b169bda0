#include "pipeline/bench_video_tokenizer.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include <malloc.h>

#include "framework/config/config.h"
#include "framework/io/module_io.h"
#include "framework/modality/clip_signal.h"
#include "framework/modality/modality.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "pipeline/tokenizer_setup.h"

namespace egom2p::pipeline {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// PSNR of two signals in [-1, 1] (peak-to-peak 2).
double psnr(const at::Tensor& a, const at::Tensor& b) {
  const double mse = (a.to(at::kDouble) - b.to(at::kDouble)).pow(2).mean().item<double>();
  return mse > 0 ? 10.0 * std::log10(4.0 / mse) : INFINITY;
}

// Linux: freed memory back to the system, then VmHWM reset to the resident size, so that each
// precision's peak is its own.
void reset_peak_memory() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

std::pair<int64_t, int64_t> encoder_decoder_parameters(const Tokenizer& tok) {
  int64_t enc = 0, dec = 0;
  for (const auto& p : tok.named_parameters()) {
    const bool decoder = p.key().rfind("decoder.", 0) == 0 || p.key().rfind("post_quant_conv.", 0) == 0;
    (decoder ? dec : enc) += p.value().numel();
  }
  return {enc, dec};
}

struct Run {
  at::Tensor tokens, reconstruction;
  double encode_s = 0, decode_s = 0;
  int64_t peak = 0, weights = 0;  // resident bytes: the peak while running, the model's before
  std::pair<int64_t, int64_t> parameters;
};

Run run_precision(const std::string& file, std::vector<std::string> overrides, const VideoTokenizerBenchOptions& o,
                  const std::string& precision, const at::Tensor& x) {
  const std::string t = "modalities." + o.modality + ".tokenizer.";
  const std::vector<std::string> set{t + "encode_precision=" + precision, t + "decode_precision=" + precision};
  overrides.insert(overrides.end(), set.begin(), set.end());
  std::shared_ptr<Tokenizer> tok;
  std::unique_ptr<Config> config;
  if (!o.tokenizer.empty()) {
    TrainedTokenizer trained = load_trained_tokenizer(o.tokenizer, c10::Device(c10::kCPU), set);
    tok = trained.tokenizer;
    config = std::move(trained.config);
  } else {
    config = std::make_unique<Config>(load_config(file, overrides));
    torch::manual_seed(static_cast<uint64_t>(config->seed));  // the same random weights for each precision
    tok = config->modality(o.modality).make_tokenizer();
  }
  tok->eval();
  reset_peak_memory();
  Run r;
  r.weights = memory_usage().rss;
  r.parameters = encoder_decoder_parameters(*tok);
  r.tokens = tok->encode(x, {});  // warm-up
  tok->decode(r.tokens);
  auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < o.repeats; ++i) r.tokens = tok->encode(x, {});
  r.encode_s = seconds_since(t0) / static_cast<double>(o.repeats);
  t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < o.repeats; ++i) r.reconstruction = tok->decode(r.tokens);
  r.decode_s = seconds_since(t0) / static_cast<double>(o.repeats);
  r.peak = memory_usage().peak_rss;
  return r;
}

}  // namespace

void bench_video_tokenizer(const std::string& file, const std::vector<std::string>& overrides,
                           const VideoTokenizerBenchOptions& o) {
  torch::NoGradGuard no_grad;
  // The clips the benchmarked tokenizer takes: a tokenizer folder's own, else the config's.
  const Config config = o.tokenizer.empty() ? load_config(file, overrides) : load_tokenizer_config(o.tokenizer);
  const Modality& modality = o.tokenizer.empty() ? config.modality(o.modality) : tokenizer_modality(config);
  EGOM2P_CHECK(modality.name() == o.modality, UsageError, "--tokenizer {}: a {} tokenizer, not a {} one (--modality)",
               o.tokenizer, modality.name(), o.modality);
  const SignalShape shape = modality.signal();
  at::Tensor x;
  if (!o.input.empty()) {
    x = modality.read_footage(o.input, FootageOptions{})
            .values.unsqueeze(0)
            .expand({o.batch, -1, -1, -1, -1})
            .contiguous();
  } else {
    x = torch::rand({o.batch, shape.num_frames, shape.channels, shape.height, shape.width}) * 2 - 1;
  }
  std::vector<std::string> precisions =
      o.precision == "both" ? std::vector<std::string>{"fp32", "bf16"} : std::vector<std::string>{o.precision};
  fmt::print("bench tokenizer: {} {} clips of {}x{}x{}, batch {}, {} timed calls, {}\n", o.modality,
             o.input.empty() ? "random" : o.input, shape.num_frames, shape.width, shape.height, o.batch, o.repeats,
             describe_runtime());
  std::vector<Run> runs;
  for (const std::string& p : precisions) {
    runs.push_back(run_precision(file, overrides, o, p, x));
    const Run& r = runs.back();
    if (runs.size() == 1)
      fmt::print("bench tokenizer: {:.1f}M encoder + {:.1f}M decoder parameters\n",
                 static_cast<double>(r.parameters.first) / 1e6, static_cast<double>(r.parameters.second) / 1e6);
    const double clips = static_cast<double>(o.batch);
    fmt::print(
        "bench tokenizer: {}: encode {:.2f} s/call ({:.2f} clips/s), decode {:.2f} s/call ({:.2f} clips/s), "
        "encode + decode {:.2f} s per clip; peak resident {:.0f} MB ({:.0f} MB before the first call); "
        "reconstruction PSNR {:.2f} dB\n",
        p, r.encode_s, clips / r.encode_s, r.decode_s, clips / r.decode_s, (r.encode_s + r.decode_s) / clips,
        static_cast<double>(r.peak) / 1e6, static_cast<double>(r.weights) / 1e6, psnr(r.reconstruction, x));
  }
  if (runs.size() == 2) {
    const double same = runs[0].tokens.eq(runs[1].tokens).to(at::kDouble).mean().item<double>();
    fmt::print(
        "bench tokenizer: bf16 / fp32: {:.2f}x encode, {:.2f}x decode; {:.2f}% of the tokens equal; "
        "PSNR of bf16's reconstruction against fp32's {:.2f} dB\n",
        runs[0].encode_s / runs[1].encode_s, runs[0].decode_s / runs[1].decode_s, 100.0 * same,
        psnr(runs[1].reconstruction, runs[0].reconstruction));
  }
}

}  // namespace egom2p::pipeline
