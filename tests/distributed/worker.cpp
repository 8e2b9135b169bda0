#include "tests/distributed/worker.h"

#include "framework/distributed/collectives.h"
#include "framework/distributed/distributed.h"
#include "framework/io/module_io.h"
#include "framework/runtime/error.h"
#include "framework/runtime/runtime.h"
#include "framework/tokens/dirichlet_sampler.h"
#include "framework/tokens/sample_stream.h"
#include "framework/training/trainer.h"
#include "models/egom2p_model.h"
#include "models/sincos_posemb.h"
#include "tests/models/pattern_source.h"
#include "tests/models/vqvae_fixtures.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

namespace egom2p::test {
namespace {

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}
int64_t env_int(const char* name, int64_t fallback) { return std::stoll(env_or(name, std::to_string(fallback))); }

void maybe_fault(int64_t step) {
  const std::string fault = env_or("EGOM2P_DIST_FAULT", "");
  if (fault.empty() || step != env_int("EGOM2P_DIST_FAULT_STEP", -1)) return;
  std::fflush(stdout);
  std::raise(fault == "die" ? SIGKILL : SIGSTOP);
}

TrainConfig train_config() {
  TrainConfig t;
  t.steps = env_int("EGOM2P_DIST_STEPS", 6);
  t.batch_size = env_int("EGOM2P_DIST_BATCH", 8);
  t.accumulation = 2;
  t.base_lr = 3e-3 * 256 / static_cast<double>(t.batch_size);
  t.warmup_steps = 2;
  t.beta2 = 0.99;
  t.log_every = 1;
  t.checkpoint_every = 2;
  t.keep_checkpoints = 2;
  t.tensorboard = false;
  return t;
}

/// Every parameter and buffer of `model`, in order (what the tests compare).
void save_flat(torch::nn::Module& model, const std::filesystem::path& path) {
  std::vector<at::Tensor> all;
  for (const auto& p : model.parameters()) all.push_back(p.detach().clone());
  for (const auto& b : model.buffers()) all.push_back(b.detach().clone());
  torch::save(all, path.string());
}

/// Trains `model` with `step_fn` on the shared trainer; rank 0 writes <out>/model.pt, and its
/// weights before and after as <out>/initial.pt and <out>/final.pt.
void train(torch::nn::Module& model, const TrainStepFn& step_fn) {
  const std::string out = env_or("EGOM2P_DIST_OUT", "");
  if (collectives().is_main()) save_flat(model, std::filesystem::path(out) / "initial.pt");
  // Small buckets, so that several are in flight during backward.
  Trainer trainer(train_config(), model, out, GradientSync{0.01, true});
  if (env_or("EGOM2P_DIST_RESUME", "") == "1") {
    const auto from = trainer.resume();
    std::printf("worker: resumed at step %lld\n", static_cast<long long>(from ? *from : -1));
  }
  const TrainResult r = trainer.fit(step_fn, {}, false);
  if (collectives().is_main()) {
    save_module(model, (std::filesystem::path(out) / "model.pt").string());
    save_flat(model, std::filesystem::path(out) / "final.pt");
  }
  std::printf("worker: rank %lld done, %lld steps, loss %.6f\n", static_cast<long long>(collectives().rank()),
              static_cast<long long>(r.steps_done), r.last_train.at("loss"));
}

void run_egom2p() {
  torch::manual_seed(1);
  models::EgoM2PConfig c;
  c.dim = 48;
  c.encoder_layers = c.decoder_layers = 2;
  c.heads = 4;
  models::EgoM2P model(c, std::vector<models::ModalitySpec>{{"vid", 16, models::sincos_3d(2, 2, 2, 48)},
                                                            {"seq", 16, models::sincos_1d(6, 48)}});
  const PatternSource source;
  SamplerConfig sc;
  sc.input_budget = 8;
  sc.target_budget = 6;
  const DirichletSampler sampler(sc);
  const SampleStream stream(source, sampler, 1);
  const TrainConfig t = train_config();
  const int64_t world = collectives().world_size(), micro = t.batch_size / t.accumulation;
  const bool extra_term = env_or("EGOM2P_DIST_EXTRA_TERM", "") == "1";
  train(*model, [&](int64_t step, int64_t m) {
    maybe_fault(step);
    const TokenBatch batch = stream.batch(step * t.accumulation + m, micro / world, collectives().rank(), world);
    const models::EgoM2POutput out = model->forward(batch);
    LossTerms terms{out.loss, {}, 0};
    for (size_t k = 0; k < out.modality_ce.size(); ++k)
      if (out.modality_ce[k].defined()) terms.logged["loss_" + model->modalities()[k].name] = out.modality_ce[k];
    if (extra_term) terms.logged["extra"] = at::scalar_tensor(1.0);  // a term the other ranks lack
    return terms;
  });
}

void run_vqvae() {
  torch::manual_seed(2);
  models::SequenceVqVaeOptions o = models::test::tiny();
  o.config.codebook_size = 16;
  o.masked_loss = true;  // count-normalized: the ranks' shares must add up to the global loss
  models::SequenceVqVae tok(o);
  const at::Tensor x = models::test::trajectories(48, 3);
  const at::Tensor valid = at::rand({48, 60}, at::detail::createCPUGenerator(4)) > 0.3;
  tok.fit_normalization(x, valid);
  const TrainConfig t = train_config();
  const int64_t world = collectives().world_size(), micro = t.batch_size / t.accumulation;
  train(tok, [&](int64_t step, int64_t m) {
    maybe_fault(step);
    auto gen = at::detail::createCPUGenerator(static_cast<uint64_t>(1000 + step * t.accumulation + m));
    const at::Tensor idx = at::randint(x.size(0), {micro}, gen, at::kLong).slice(0, collectives().rank(), micro, world);
    const TokenizerLoss l = tok.loss(x.index_select(0, idx), valid.index_select(0, idx));
    return LossTerms{l.total,
                     {{"reconstruction", l.reconstruction},
                      {"commitment", l.commitment},
                      {"codes_replaced", at::scalar_tensor(l.stats.at("codes_replaced"))}}};
  });
}

}  // namespace

int run_distributed_worker(const std::string& scenario) {
  try {
    set_threads(1);
    DistributedConfig dc;
    dc.timeout_s = static_cast<double>(env_int("EGOM2P_DIST_TIMEOUT_S", 30));
    init_distributed(dc, launch_env(), c10::kCPU);
    if (scenario == "egom2p")
      run_egom2p();
    else if (scenario == "vqvae")
      run_vqvae();
    else
      throw UsageError("unknown worker scenario " + scenario);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "worker: error: %s\n", e.what());
    return 1;
  }
}

int spawn_worker(const std::map<std::string, std::string>& env, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
  }
  char self[] = "/proc/self/exe";
  char* argv[] = {self, nullptr};
  ::execv(self, argv);
  ::_exit(127);
}

int wait_worker(int pid, double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

}  // namespace egom2p::test
