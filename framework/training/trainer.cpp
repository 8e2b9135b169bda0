#include "framework/training/trainer.h"

#include "framework/config/config.h"
#include "framework/distributed/collectives.h"
#include "framework/distributed/gradient_reducer.h"
#include "framework/io/atomic_write.h"
#include "framework/io/module_io.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"
#include "framework/runtime/progress_bar.h"
#include "framework/runtime/runtime.h"
#include "framework/training/train_log.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>

namespace egom2p {
namespace fs = std::filesystem;

void TrainConfig::visit(ConfigVisitor& v) {
  v.key("steps", steps, "optimizer steps").positive();
  v.key("batch_size", batch_size, "samples per step (all micro-batches and ranks)").positive();
  v.key("accumulation", accumulation, "micro-batches per step (gradient accumulation)").positive();
  v.key("base_lr", base_lr, "lr = base_lr * batch_size / 256").positive();
  v.key("min_lr", min_lr, "floor of the cosine decay").at_least(0);
  v.key("warmup_steps", warmup_steps, "linear warmup steps").at_least(0);
  v.key("beta1", beta1, "AdamW beta1").in_range(0, 0.999999);
  v.key("beta2", beta2, "AdamW beta2").in_range(0, 0.999999);
  v.key("weight_decay", weight_decay, "AdamW weight decay (not on biases, norms, 1-D parameters)").at_least(0);
  v.key("clip_grad", clip_grad, "global gradient-norm clip; 0 = off").at_least(0);
  v.key("log_every", log_every, "steps between log lines").positive();
  v.key("val_every", val_every, "steps between validations; 0 = only at the end").at_least(0);
  v.key("checkpoint_every", checkpoint_every, "steps between checkpoints").positive();
  v.key("keep_checkpoints", keep_checkpoints, "checkpoints kept (the newest)").positive();
  v.key("tensorboard", tensorboard, "also log scalars as TensorBoard event files in <out>/tensorboard/");
  if (v.reading() && batch_size % accumulation != 0)
    v.fail("accumulation", fmt::format("batch_size {} is not a multiple of accumulation {}", batch_size, accumulation));
}

EGOM2P_REGISTER_CONFIG_SECTION(TrainConfig, "train", "optimization of every trainer (tokenizers, EgoM2P)");

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

void install_stop_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  });
}
bool stop_requested() { return g_stop; }
void request_stop() { g_stop = true; }
void clear_stop_request() { g_stop = false; }

std::vector<torch::optim::OptimizerParamGroup> parameter_groups(const torch::nn::Module& model, double weight_decay) {
  std::vector<at::Tensor> decay, no_decay;
  const auto* declared = dynamic_cast<const DeclaresNoDecay*>(&model);
  std::set<const void*> exempt_set;
  if (declared)
    for (const at::Tensor& t : declared->no_decay_parameters()) exempt_set.insert(t.unsafeGetTensorImpl());
  for (const auto& p : model.named_parameters(/*recurse=*/true)) {
    if (!p.value().requires_grad()) continue;
    const std::string& name = p.key();
    const bool exempt = declared ? exempt_set.count(p.value().unsafeGetTensorImpl()) > 0
                                 : p.value().dim() <= 1 || name.find("norm") != std::string::npos ||
                                       name.find("embed") != std::string::npos;
    (exempt ? no_decay : decay).push_back(p.value());
  }
  std::vector<torch::optim::OptimizerParamGroup> groups;
  auto options = [](double wd) {
    auto o = std::make_unique<torch::optim::AdamWOptions>(1e-4);
    o->weight_decay(wd);
    return o;
  };
  if (!decay.empty()) groups.emplace_back(decay, options(weight_decay));
  if (!no_decay.empty()) groups.emplace_back(no_decay, options(0.0));
  return groups;
}

namespace {
/// Averages a step's logged terms over the ranks, sums their token counts, and tells whether any
/// rank was asked to stop (so all stop at the same step). The ranks must log the same names.
bool reduce_terms(Collectives& dist, std::map<std::string, double>& terms, double& tokens, bool stop) {
  std::string names;
  for (const auto& [k, v] : terms) names += k + ",";
  const double id = static_cast<double>(std::hash<std::string>{}(names) % 1000003);
  std::vector<at::Tensor> check{at::tensor({id, -id}, at::kDouble)};
  dist.all_reduce_max(check);
  EGOM2P_CHECK(check[0][0].item<double>() == id && check[0][1].item<double>() == -id, DistributedError,
               "rank {}: the ranks' train steps return different loss terms (this rank: {})", dist.rank(), names);
  std::vector<double> values;
  for (const auto& [k, v] : terms) values.push_back(v);
  values.push_back(tokens);
  values.push_back(stop ? 1.0 : 0.0);
  std::vector<at::Tensor> sum{at::tensor(values, at::kDouble)};
  dist.all_reduce_sum(sum);
  const auto* total = sum[0].data_ptr<double>();
  size_t i = 0;
  for (auto& [k, v] : terms) v = total[i++] / static_cast<double>(dist.world_size());
  tokens = total[i++];
  return total[i] > 0;
}
}  // namespace

std::unique_ptr<GradientReducer> join_data_parallel(torch::nn::Module& model, const GradientSync& sync) {
  Collectives& dist = collectives();
  if (!dist.distributed()) return nullptr;
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> state;
  for (const auto& p : model.parameters()) state.push_back(p);
  for (const auto& b : model.buffers()) state.push_back(b);
  dist.broadcast(state, 0);
  return std::make_unique<GradientReducer>(model.parameters(), sync.bucket_mb, sync.overlap);
}

struct Trainer::Impl {
  TrainConfig config;
  torch::nn::Module& model;
  fs::path run_dir;
  GradientSync sync;
  std::unique_ptr<torch::optim::AdamW> optimizer;
  WarmupCosine schedule;

  Impl(TrainConfig c, torch::nn::Module& m, std::string dir, GradientSync s)
      : config(std::move(c)), model(m), run_dir(std::move(dir)), sync(s) {
    optimizer = std::make_unique<torch::optim::AdamW>(parameter_groups(model, config.weight_decay),
                                                      torch::optim::AdamWOptions(config.peak_lr())
                                                          .betas({config.beta1, config.beta2})
                                                          .weight_decay(config.weight_decay));
    for (auto& g : optimizer->param_groups()) {
      auto& o = static_cast<torch::optim::AdamWOptions&>(g.options());
      o.betas({config.beta1, config.beta2});
    }
    schedule = WarmupCosine{config.peak_lr(), config.min_lr, config.warmup_steps, config.steps};
  }

  fs::path checkpoint_root() const { return run_dir / "checkpoints"; }
  fs::path log_path() const { return run_dir / "train_log.csv"; }
};

Trainer::Trainer(TrainConfig config, torch::nn::Module& model, std::string run_dir, GradientSync sync)
    : impl_(std::make_unique<Impl>(std::move(config), model, std::move(run_dir), sync)) {}

Trainer::~Trainer() = default;

std::vector<std::string> Trainer::checkpoints() const {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(impl_->checkpoint_root(), ec)) return out;
  for (const auto& e : fs::directory_iterator(impl_->checkpoint_root())) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name.rfind("step_", 0) == 0 && fs::exists(e.path() / "state.txt"))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());  // step_%010d sorts by step
  return out;
}

void Trainer::save_checkpoint() {
  if (!collectives().is_main()) return;
  const fs::path dir = impl_->checkpoint_root() / fmt::format("step_{:010d}", step_);
  fs::create_directories(dir.parent_path());
  AtomicDir tmp(dir);
  {
    torch::serialize::OutputArchive model;
    impl_->model.save(model);
    model.save_to((tmp.temp_path() / "model.pt").string());
  }
  {
    torch::serialize::OutputArchive optimizer;
    impl_->optimizer->save(optimizer);
    optimizer.save_to((tmp.temp_path() / "optimizer.pt").string());
  }
  {
    torch::serialize::OutputArchive rng;
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    rng.write("cpu", generator.get_state());
    rng.save_to((tmp.temp_path() / "rng.pt").string());
  }
  write_file_atomic(tmp.temp_path() / "state.txt", fmt::format("step {}\n", step_));
  tmp.commit();
  // Keep the newest K.
  const auto all = checkpoints();
  for (size_t i = 0; i + static_cast<size_t>(impl_->config.keep_checkpoints) < all.size(); ++i) {
    std::error_code ec;
    fs::remove_all(all[i], ec);
  }
}

std::optional<int64_t> Trainer::resume() {
  const auto all = checkpoints();
  if (all.empty()) return std::nullopt;
  const fs::path dir = all.back();
  std::ifstream state(dir / "state.txt");
  std::string word;
  int64_t step = -1;
  state >> word >> step;
  EGOM2P_CHECK(word == "step" && step >= 0, DataError, "{}: unreadable checkpoint state", (dir / "state.txt").string());
  try {
    load_module(impl_->model, (dir / "model.pt").string());
    torch::serialize::InputArchive optimizer;
    optimizer.load_from((dir / "optimizer.pt").string());
    impl_->optimizer->load(optimizer);
    torch::serialize::InputArchive rng;
    rng.load_from((dir / "rng.pt").string());
    at::Tensor state_tensor;
    rng.read("cpu", state_tensor);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(state_tensor);
  } catch (const c10::Error& e) {
    throw DataError(fmt::format("{}: cannot load the checkpoint (another model or config?): {}", dir.string(),
                                e.what_without_backtrace()));
  } catch (const DataError& e) {  // load_module: a tensor of another name or shape
    throw DataError(
        fmt::format("{}: cannot load the checkpoint (another model or config?): {}", dir.string(), e.what()));
  }
  step_ = step;
  // Log rows written after this checkpoint belong to the lost part of the run.
  if (collectives().is_main() && fs::exists(impl_->log_path())) {
    std::ifstream in(impl_->log_path());
    std::string line, kept;
    bool header = true;
    while (std::getline(in, line)) {
      if (header || std::stoll(line.substr(0, line.find(','))) <= step) kept += line + "\n";
      header = false;
    }
    write_file_atomic(impl_->log_path(), kept);
  }
  log::info("resumed from {} (step {})", dir.string(), step);
  return step;
}

namespace {
/// One optimizer step's micro-batches: the mean of each logged term over the micro-batches that
/// report it (a modality without targets in one micro-batch does not pull its loss towards 0).
struct StepTerms {
  std::map<std::string, double> terms;
  double tokens = 0;
};

StepTerms accumulate_micro_batches(const TrainStepFn& step_fn, int64_t step, int64_t accumulation,
                                   GradientReducer* reducer) {
  StepTerms out;
  std::map<std::string, double> reported;
  for (int64_t micro = 0; micro < accumulation; ++micro) {
    const LossTerms terms = step_fn(step, micro);
    EGOM2P_CHECK(terms.loss.defined() && terms.loss.numel() == 1, UsageError, "train step returned no scalar loss");
    if (reducer) reducer->begin_backward(micro + 1 == accumulation);
    (terms.loss / static_cast<double>(accumulation)).backward();
    out.terms["loss"] += terms.loss.detach().item<double>();
    reported["loss"] += 1;
    for (const auto& [k, v] : terms.logged) {
      EGOM2P_CHECK(k != "loss", UsageError, "train step logs a term named \"loss\" besides its loss");
      out.terms[k] += v.detach().item<double>();
      reported[k] += 1;
    }
    out.tokens += terms.tokens;
  }
  for (auto& [k, v] : out.terms) v /= reported[k];
  return out;
}

std::unique_ptr<ProgressBar> train_progress_bar(bool show, int64_t steps) {
  if (!show) return nullptr;
  ProgressBarOptions o;
  o.label = "train";
  o.unit = "steps";
  return std::make_unique<ProgressBar>(std::max<int64_t>(0, steps), o);
}
}  // namespace

TrainResult Trainer::fit(const TrainStepFn& step_fn, const ValidateFn& validate, bool progress) {
  install_stop_handlers();
  Impl& m = *impl_;
  const TrainConfig& c = m.config;
  TrainResult result;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<at::Tensor> params;
  for (const auto& g : m.optimizer->param_groups())
    for (const auto& p : g.params()) params.push_back(p);
  Collectives& dist = collectives();
  const std::unique_ptr<GradientReducer> reducer = join_data_parallel(m.model, m.sync);
  const std::unique_ptr<ProgressBar> bar = train_progress_bar(progress && dist.is_main(), c.steps - step_);
  TrainLog train_log(m.run_dir, dist.is_main(), c.tensorboard);
  const auto validate_now = [&] {
    result.last_val = validate(step_);
    train_log.validation(step_, result.last_val);
  };
  m.model.train();
  while (step_ < c.steps) {
    const double lr = m.schedule(step_);
    for (auto& g : m.optimizer->param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    m.optimizer->zero_grad();
    StepTerms step = accumulate_micro_batches(step_fn, step_, c.accumulation, reducer.get());
    std::map<std::string, double>& terms = step.terms;
    bool stop = stop_requested();
    if (reducer) {
      reducer->finish();
      stop = reduce_terms(dist, terms, step.tokens, stop);
    }
    result.tokens += step.tokens;
    EGOM2P_CHECK(std::isfinite(terms["loss"]), DataError, "training diverged at step {}: loss {}", step_,
                 terms["loss"]);
    if (c.clip_grad > 0) terms["grad_norm"] = torch::nn::utils::clip_grad_norm_(params, c.clip_grad);
    m.optimizer->step();
    ++step_;
    result.last_train = terms;
    if (step_ % c.log_every == 0 || step_ == c.steps) train_log.train(step_, terms, lr, seconds_since(t0));
    if (bar) {
      std::string postfix = fmt::format("loss {:.4g}", terms["loss"]);
      if (result.tokens > 0) postfix += fmt::format(" {:.0f} tok/s", result.tokens / std::max(1e-9, seconds_since(t0)));
      bar->advance(1, postfix);
    }
    if (validate && c.val_every > 0 && step_ % c.val_every == 0 && step_ < c.steps) {
      validate_now();
      m.model.train();
    }
    if (step_ % c.checkpoint_every == 0 && step_ < c.steps) save_checkpoint();
    if (stop) {
      result.interrupted = true;
      break;
    }
  }
  if (bar) bar->finish();
  save_checkpoint();
  if (validate && !result.interrupted) validate_now();
  result.steps_done = step_;
  result.seconds = seconds_since(t0);
  if (result.interrupted) log::warn("training stopped by a signal at step {}; resume with the same command", step_);
  return result;
}

}  // namespace egom2p
