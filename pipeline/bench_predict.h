#pragma once
// What `egom2p bench predict` measures: the latency of any-to-any inference on one 2 s clip
// (batch 1, warm) for a benchmark task, against the number of decoding steps, with and without
// classifier-free guidance: the conditions' tokenization, the model's decoding, the target's
// detokenization, and their sum.

#include "framework/clips/clip_store.h"
#include "pipeline/eval_benchmark.h"
#include "pipeline/pretrained_model.h"

#include <string>
#include <vector>

namespace egom2p::pipeline {

/// The first clip of the split (datasets in order) that has every modality in `needs`;
/// DataError naming the store, split and modalities when none has.
Clip first_clip_with(const ClipStore& store, const std::string& split, const std::vector<std::string>& needs);

struct PredictTiming {
  int64_t steps = 0;
  double cfg = 1;
  double tokenize_s = 0, model_s = 0, detokenize_s = 0, total_s = 0;  // each the best of the repeats
};

/// The task on `clip` at cfg 2 then 1, each over the decoding steps 1, 2, 5, 10 (sequence
/// targets) or 1, 3, 6, 12 (video) up to the target's token count: the best of `repeats`
/// timed calls after a warm-up.
std::vector<PredictTiming> time_prediction(const PretrainedModel& pm, const Clip& clip, const EvalTask& task,
                                           int64_t repeats, c10::Device device);

}  // namespace egom2p::pipeline
