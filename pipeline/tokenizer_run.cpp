#include "pipeline/tokenizer_run.h"

#include "pipeline/tokenizer_reconstructions.h"
#include "pipeline/tokenizer_setup.h"

#include "framework/clips/clip_dataset.h"
#include "framework/distributed/collectives.h"
#include "framework/distributed/distributed.h"
#include "framework/io/atomic_write.h"
#include "framework/io/folder_lock.h"
#include "framework/io/module_io.h"
#include "framework/modality/tokenizer.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/runtime/runtime.h"
#include "framework/training/autocast_scope.h"
#include "framework/training/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>
#include <torch/torch.h>

#include <filesystem>
#include <optional>

namespace egom2p::pipeline {
namespace {
namespace fs = std::filesystem;

/// The config, the runtime it set up, and the modality's untrained tokenizer on its device.
struct Setup {
  Config config;
  RunContext rc;
  const Modality* modality = nullptr;
  std::shared_ptr<Tokenizer> tokenizer;
};

Setup setup(Config config) {
  Setup s{std::move(config), {}, nullptr, nullptr};
  s.rc = init_runtime(s.config.runtime, s.config.seed, s.config.out);
  s.modality = &s.config.modality(tokenizer_modality_name(s.config));
  s.tokenizer = s.modality->make_tokenizer();
  s.tokenizer->to(s.rc.device);
  return s;
}

// Clips per encode/decode call: bounds the activations of the video tokenizer.
constexpr int64_t kEvalBatch = 32;

/// Metrics of the reconstructions of `data`; `reconstruction`, when given, receives them.
std::map<std::string, double> evaluate(const Modality& modality, Tokenizer& tok, const ClipTensors& data,
                                       at::Tensor* reconstruction = nullptr) {
  torch::NoGradGuard no_grad;
  tok.eval();
  std::vector<at::Tensor> tokens, recs;
  for (int64_t i = 0; i < data.size(); i += kEvalBatch) {
    const int64_t n = std::min(kEvalBatch, data.size() - i);
    const at::Tensor t = tok.encode(data.signal.values.narrow(0, i, n), data.signal.valid.narrow(0, i, n));
    recs.push_back(tok.decode(t));
    tokens.push_back(t);
  }
  const at::Tensor all = at::cat(tokens);
  ClipSignal rec{at::cat(recs), data.signal.valid};
  if (reconstruction) *reconstruction = rec.values;
  std::map<std::string, double> m = modality.metrics(rec, data.signal);
  m["codes_used"] =
      static_cast<double>(std::get<0>(at::_unique(all)).numel()) / static_cast<double>(tok.codebook_size());
  return m;
}

std::string format_metrics(const std::map<std::string, double>& m) {
  std::string out;
  for (const auto& [k, v] : m) out += fmt::format("{}{} {:.6g}", out.empty() ? "" : ", ", k, v);
  return out;
}

/// The training clips and the validation ones (the training clips, with a warning, when the
/// validation split has none).
std::pair<ClipTensors, ClipTensors> training_clips(const Setup& s, bool main) {
  const auto& data = s.config.section<TokenizerDataConfig>("tokenizer");
  ClipTensors clips = load_clip_tensors(data.clips, *s.modality, data.datasets, data.train_split);
  ClipTensors val;
  try {
    val = load_clip_tensors(data.clips, *s.modality, data.datasets, data.val_split, data.val_max_clips);
  } catch (const DataError& e) {
    if (main) log::warn("{}; validating on the training clips", e.what());
    val = clips;
  }
  return {std::move(clips), std::move(val)};
}

/// One micro-batch of the global batch, drawn from (seed, step, micro); rank r of W takes its
/// samples r, r + W, ...
TrainStepFn tokenizer_train_step(const Setup& s, const ClipTensors& clips) {
  const TrainConfig& train = s.config.section<TrainConfig>("train");
  const bool bf16 = s.config.section<TokenizerDataConfig>("tokenizer").train_precision == "bf16";
  const uint64_t seed = static_cast<uint64_t>(s.config.seed);
  const int64_t micro = train.batch_size / train.accumulation;
  return [&s, &clips, train, bf16, seed, micro](int64_t step, int64_t m) {
    Collectives& dist = collectives();
    auto gen = at::detail::createCPUGenerator(seed * 1000003u + static_cast<uint64_t>(step * train.accumulation + m));
    const at::Tensor idx =
        at::randint(clips.size(), {micro}, gen, at::kLong).slice(0, dist.rank(), micro, dist.world_size());
    s.tokenizer->set_training_progress(static_cast<double>(step) / static_cast<double>(train.steps));
    AutocastScope autocast(bf16);
    const TokenizerLoss l =
        s.tokenizer->loss(clips.signal.values.index_select(0, idx), clips.signal.valid.index_select(0, idx));
    LossTerms terms{l.total, {{"reconstruction", l.reconstruction}}};
    if (l.commitment.defined()) terms.logged["commitment"] = l.commitment;  // FSQ has none
    for (const auto& [k, v] : l.stats) terms.logged[k] = at::scalar_tensor(v);
    return terms;
  };
}

/// What can be refused before any clip is read.
void check_training(const Setup& s) {
  const auto& data = s.config.section<TokenizerDataConfig>("tokenizer");
  EGOM2P_CHECK(!s.tokenizer->parameters().empty(), UsageError,
               "tokenizer.modality '{}': its configured tokenizer has nothing to train (a TorchScript pair?)",
               data.modality);
  const TrainConfig& train = s.config.section<TrainConfig>("train");
  const int64_t micro = train.batch_size / train.accumulation, world = collectives().world_size();
  EGOM2P_CHECK(micro % world == 0, UsageError,
               "train.batch_size: {} samples per micro-batch (batch_size / accumulation) do not split over {} ranks",
               micro, world);
  EGOM2P_CHECK(data.train_precision != "bf16" || s.rc.device.is_cpu(), UsageError,
               "tokenizer.train_precision bf16 is CPU autocast; use fp32 on {}", s.rc.device.str());
}

// Clip i of `data` and its reconstruction as files under `folder`.
void write_one(const Modality& modality, const ClipTensors& data, const at::Tensor& rec, int64_t i,
               const fs::path& folder) {
  const ClipSignal input{data.signal.values[i], data.signal.valid[i],
                         data.signal.range.defined() ? data.signal.range[i] : at::Tensor()};
  write_reconstruction(modality, input, rec[i], folder.string());
}

/// --write's folder per footage, named by its file (or folder) without extension; two footage
/// of one name would overwrite each other's, so they are refused before any work.
std::vector<fs::path> footage_folders(const TokenizerEvalRequest& o) {
  std::vector<fs::path> folders;
  for (const std::string& path : o.footage) {
    fs::path name = fs::path(path).lexically_normal();
    if (name.filename().empty()) name = name.parent_path();  // "frames/"
    folders.push_back(fs::path(o.write_dir) / name.stem());
    if (o.write_dir.empty()) continue;
    for (size_t j = 0; j + 1 < folders.size(); ++j)
      EGOM2P_CHECK(folders[j] != folders.back(), UsageError,
                   "--write: footage {} and {} would both be written to {}: expected files of different names",
                   o.footage[j], path, folders.back().string());
  }
  return folders;
}

// Real frames outside a clip store, one clip each.
void evaluate_footage(const Setup& s, const TokenizerEvalRequest& o) {
  const std::vector<fs::path> folders = footage_folders(o);
  const std::string& name = s.modality->name();
  for (size_t k = 0; k < o.footage.size(); ++k) {
    const std::string& path = o.footage[k];
    const ClipSignal one = s.modality->read_footage(path, o.footage_options);
    ClipTensors clip;
    clip.signal = {one.values.unsqueeze(0), one.valid.unsqueeze(0),
                   one.range.defined() ? one.range.unsqueeze(0) : at::Tensor()};
    clip.ids = {path};
    at::Tensor rec;
    fmt::print("tokenizer eval: {} on {}: {}\n", name, path,
               format_metrics(evaluate(*s.modality, *s.tokenizer, clip, &rec)));
    if (o.write_dir.empty()) continue;
    write_one(*s.modality, clip, rec, 0, folders[k]);
    fmt::print("tokenizer eval: wrote its reconstruction into {}\n", folders[k].string());
  }
}

void evaluate_split(const Setup& s, const TokenizerEvalRequest& o) {
  const auto& data = s.config.section<TokenizerDataConfig>("tokenizer");
  const std::string split = o.split.empty() ? data.val_split : o.split;
  const ClipTensors clips =
      load_clip_tensors(o.clips.empty() ? data.clips : o.clips, *s.modality, data.datasets, split, o.max_clips);
  at::Tensor rec;
  const auto m = evaluate(*s.modality, *s.tokenizer, clips, &rec);
  fmt::print("tokenizer eval: {} on {} clips of '{}'\n", s.modality->name(), clips.size(), split);
  for (const auto& [k, v] : m) fmt::print("{:>12}  {:.6g}\n", k, v);
  if (o.write_dir.empty()) return;
  // The first clips of the evaluated ones, under <dataset>/<split>/<clip>.
  const int64_t n = std::min(o.write_clips, clips.size());
  for (int64_t i = 0; i < n; ++i)
    write_one(*s.modality, clips, rec, i, fs::path(o.write_dir) / clips.ids[static_cast<size_t>(i)]);
  fmt::print("tokenizer eval: wrote {} reconstruction{} under {}\n", n, n == 1 ? "" : "s", o.write_dir);
}
}  // namespace

void train_tokenizer(Config config, bool resume) {
  const auto dc = config.section<DistributedConfig>("distributed");
  Setup s = setup(std::move(config));
  init_distributed(dc, launch_env(), s.rc.device);  // before the first collective (the trainer's broadcast)
  const bool main = collectives().is_main();
  check_training(s);
  const std::pair<ClipTensors, ClipTensors> data = training_clips(s, main);
  const ClipTensors &clips = data.first, &val = data.second;
  std::optional<FolderLock> lock;
  if (main) {  // beside the weights, so `egom2p tokenize` can rebuild this tokenizer from the folder alone
    lock.emplace(s.config.out, "tokenizer train");
    write_file_atomic(fs::path(s.config.out) / kTokenizerConfigFile, s.config.dump());
    fmt::print("tokenizer train: {} on {} clips ({} val), {} tokens x {} codes, {} parameters\n", s.modality->name(),
               clips.size(), val.size(), s.modality->layout().grid_string(), s.tokenizer->codebook_size(),
               count_parameters(*s.tokenizer));
  }
  s.tokenizer->fit_normalization(clips.signal.values, clips.signal.valid);
  Trainer trainer(s.config.section<TrainConfig>("train"), *s.tokenizer, s.config.out,
                  GradientSync{dc.bucket_mb, dc.overlap});
  if (resume) {
    const auto from = trainer.resume();
    if (main)
      fmt::print("tokenizer train: {}\n",
                 from ? fmt::format("resumed at step {}", *from) : "no checkpoint, starting fresh");
  }
  const TrainResult r = trainer.fit(tokenizer_train_step(s, clips), [&](int64_t step) {
    auto m = evaluate(*s.modality, *s.tokenizer, val);  // every rank the same (no collective)
    if (main) fmt::print("tokenizer train: step {}: {}\n", step, format_metrics(m));
    return m;
  });
  if (!main) return;
  const fs::path final_path = fs::path(s.config.out) / kTokenizerWeightsFile;
  save_module(*s.tokenizer, final_path.string());
  fmt::print("tokenizer train: {} steps in {:.1f} s{}; val {}\n", r.steps_done, r.seconds,
             r.interrupted ? " (stopped by a signal)" : "", format_metrics(r.last_val));
  fmt::print("tokenizer train: weights in {}\n", final_path.string());
}

void evaluate_tokenizer(Config config, const TokenizerEvalRequest& o) {
  Setup s = setup(std::move(config));
  const std::string path =
      o.checkpoint.empty() ? (fs::path(s.config.out) / kTokenizerWeightsFile).string() : o.checkpoint;
  if (!s.tokenizer->parameters().empty()) {  // a TorchScript pair brings its own weights
    EGOM2P_CHECK(fs::exists(path), IoError, "{}: no tokenizer weights (train first, or pass --checkpoint)", path);
    load_module(*s.tokenizer, path);
  }
  if (!o.footage.empty())
    evaluate_footage(s, o);
  else
    evaluate_split(s, o);
}

}  // namespace egom2p::pipeline
