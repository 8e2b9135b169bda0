#include "pipeline/bench_tokenizer.h"

#include "framework/io/module_io.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"

#include <torch/torch.h>

#include <chrono>

namespace egom2p::pipeline {

TokenizerThroughput time_sequence_tokenizer(const Modality& modality, int64_t batch, int64_t repeats) {
  EGOM2P_CHECK(modality.kind() == ModalityKind::kSequence, UsageError,
               "{} is a video modality: its bench is bench_video_tokenizer", modality.name());
  auto tok = modality.make_tokenizer();
  tok->eval();
  torch::NoGradGuard no_grad;
  const SignalShape shape = modality.signal();
  const at::Tensor x = torch::randn({batch, shape.num_frames, shape.channels});
  const at::Tensor mask = torch::ones({batch, shape.num_frames}, torch::kBool);
  TokenizerThroughput r{count_parameters(*tok), tok->codebook_size(), batch, repeats};
  at::Tensor tokens = tok->encode(x, mask);  // warm-up
  tok->decode(tokens);
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < repeats; ++i) tokens = tok->encode(x, mask);
  r.encode_s = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < repeats; ++i) tok->decode(tokens);
  r.decode_s = seconds_since(t1);
  return r;
}

}  // namespace egom2p::pipeline
