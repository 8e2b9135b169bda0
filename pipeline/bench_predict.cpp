#include "pipeline/bench_predict.h"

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

namespace egom2p::pipeline {
namespace {
using Clock = std::chrono::steady_clock;

/// One call: the conditions' tokens, the decoding, the target's decoding back to a signal.
PredictTiming time_call(const PretrainedModel& pm, models::Generator& generator,
                        const std::vector<std::pair<int64_t, ClipSignal>>& inputs, int64_t target,
                        const models::GenerationOptions& g, c10::Device device) {
  PredictTiming t{g.steps, g.cfg};
  const auto t0 = Clock::now();
  models::ClipTokens conditions(static_cast<size_t>(pm.num_modalities()));
  for (const auto& [m, s] : inputs) conditions[static_cast<size_t>(m)] = pm.encode_clip(m, s);
  t.tokenize_s = seconds_since(t0);
  const auto t1 = Clock::now();
  const at::Tensor codes = generator.generate({conditions}, target, g);
  t.model_s = seconds_since(t1);
  const auto t2 = Clock::now();
  const at::Tensor out = pm.tokenizer(target).decode(codes.to(device)).cpu();
  t.detokenize_s = seconds_since(t2);
  t.total_s = t.tokenize_s + t.model_s + t.detokenize_s;
  return t;
}

void keep_best(PredictTiming& best, const PredictTiming& t) {
  best.tokenize_s = std::min(best.tokenize_s, t.tokenize_s);
  best.model_s = std::min(best.model_s, t.model_s);
  best.detokenize_s = std::min(best.detokenize_s, t.detokenize_s);
  best.total_s = std::min(best.total_s, t.total_s);
}
}  // namespace

Clip first_clip_with(const ClipStore& store, const std::string& split, const std::vector<std::string>& needs) {
  namespace fs = std::filesystem;
  for (const std::string& ds : store.datasets()) {
    if (!fs::is_directory(store.root() / ds / split)) continue;
    for (const std::string& id : store.clip_ids(ds, split)) {
      Clip c = store.open(ds, split, id);
      if (std::all_of(needs.begin(), needs.end(), [&](const std::string& m) { return c.has(m); })) return c;
    }
  }
  throw DataError(fmt::format("{}: no clip of split '{}' has {}", store.root().string(), split, join(needs, ", ")));
}

std::vector<PredictTiming> time_prediction(const PretrainedModel& pm, const Clip& clip, const EvalTask& task,
                                           int64_t repeats, c10::Device device) {
  torch::NoGradGuard no_grad;
  models::Generator generator(pm.model);
  const int64_t target = pm.modality_index(task.target);
  std::vector<std::pair<int64_t, ClipSignal>> inputs;
  for (const auto& name : task.conditions) {
    const int64_t m = pm.modality_index(name);
    inputs.emplace_back(m, pm.modality(m).read(clip));
  }
  const int64_t n = pm.model->modalities()[static_cast<size_t>(target)].posemb.size(0);
  const bool sequence = pm.modality(target).kind() == ModalityKind::kSequence;
  const std::vector<int64_t> step_counts =
      sequence ? std::vector<int64_t>{1, 2, 5, 10} : std::vector<int64_t>{1, 3, 6, 12};
  std::vector<PredictTiming> rows;
  for (const double cfg : {2.0, 1.0})
    for (const int64_t steps : step_counts) {
      if (steps > n) continue;
      models::GenerationOptions g;
      g.steps = steps, g.cfg = cfg;
      PredictTiming best{steps, cfg, 1e30, 1e30, 1e30, 1e30};
      time_call(pm, generator, inputs, target, g, device);  // warm-up
      for (int64_t r = 0; r < repeats; ++r) keep_best(best, time_call(pm, generator, inputs, target, g, device));
      rows.push_back(best);
    }
  return rows;
}

}  // namespace egom2p::pipeline
