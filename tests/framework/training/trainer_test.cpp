#include "framework/training/trainer.h"
#include "tests/test_support.h"

#include <torch/torch.h>

#include <csignal>

using namespace egom2p;

namespace {

struct NetImpl : torch::nn::Module {
  NetImpl() {
    fc1 = register_module("fc1", torch::nn::Linear(4, 16));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({16})));
    fc2 = register_module("fc2", torch::nn::Linear(16, 1));
  }
  at::Tensor forward(const at::Tensor& x) { return fc2(torch::tanh(norm(fc1(x)))); }
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(Net);

TrainConfig small_config() {
  TrainConfig c;
  c.steps = 20;
  c.batch_size = 32;
  c.accumulation = 2;
  c.base_lr = 0.1 * 256 / 32;  // peak 0.1
  c.warmup_steps = 3;
  c.checkpoint_every = 5;
  c.keep_checkpoints = 2;
  c.log_every = 2;
  return c;
}

// A batch that depends only on (step, micro), plus some dropout-like randomness drawn from the
// global generator, so resuming must restore the RNG too.
TrainStepFn regression(Net& net) {
  return [&net](int64_t step, int64_t micro) {
    auto gen = at::detail::createCPUGenerator(static_cast<uint64_t>(1000 * step + micro));
    const auto x = torch::randn({16, 4}, gen);
    const auto y = (x.sum(1, true) * 0.5).sin();
    const auto noise = torch::rand({16, 1}) * 1e-3;  // global RNG
    const auto loss = torch::mse_loss(net->forward(x) + noise, y);
    return LossTerms{loss, {{"mse", loss.detach()}}};
  };
}

}  // namespace

TEST_CASE("warmup + cosine schedule", "[unit][trainer]") {
  const WarmupCosine s{1.0, 0.1, 10, 110};
  CHECK(s(0) == 0);
  CHECK(s(5) == Approx(0.5));
  CHECK(s(10) == Approx(1.0));
  CHECK(s(60) == Approx(0.55));
  CHECK(s(110) == Approx(0.1));
  CHECK(s(500) == Approx(0.1));
  TrainConfig c;
  c.base_lr = 5e-5;
  c.batch_size = 512;
  CHECK(c.peak_lr() == Approx(1e-4));  // the paper's gaze tokenizer: 5e-5 x 512 / 256
}

TEST_CASE("parameter groups: no weight decay on biases and norms", "[unit][trainer]") {
  Net net;
  const auto groups = parameter_groups(*net, 0.05);
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].params().size() == 2);  // fc1.weight, fc2.weight
  CHECK(groups[1].params().size() == 4);  // biases, norm weight and bias
  CHECK(static_cast<const torch::optim::AdamWOptions&>(groups[1].options()).weight_decay() == 0);
}

TEST_CASE("trainer: a run stopped by a signal and resumed equals an uninterrupted run", "[unit][trainer]") {
  test::TempDir dir;
  torch::manual_seed(1);
  Net a;
  torch::manual_seed(1);
  Net b;
  {
    torch::manual_seed(7);
    Trainer t(small_config(), *a, (dir / "a").string());
    const TrainResult r = t.fit(regression(a), {}, false);
    CHECK(r.steps_done == 20);
    CHECK_FALSE(r.interrupted);
    CHECK(t.checkpoints().size() == 2);  // keep the newest 2
  }
  {
    torch::manual_seed(7);
    Trainer t(small_config(), *b, (dir / "b").string());
    auto fn = regression(b);
    const TrainResult r = t.fit(
        [&](int64_t step, int64_t micro) {
          if (step == 11 && micro == 1) std::raise(SIGINT);  // as a user's Ctrl-C
          return fn(step, micro);
        },
        {}, false);
    CHECK(r.interrupted);
    CHECK(r.steps_done == 12);
    clear_stop_request();
  }
  torch::manual_seed(12345);  // the resumed process starts with other RNG state
  Net c;
  {
    Trainer t(small_config(), *c, (dir / "b").string());
    REQUIRE(t.resume() == std::optional<int64_t>(12));
    const TrainResult r = t.fit(regression(c), {}, false);
    CHECK(r.steps_done == 20);
  }
  const auto pa = a->parameters(), pc = c->parameters();
  for (size_t i = 0; i < pa.size(); ++i) CHECK(pa[i].equal(pc[i]));
  // The log has one row per logged step, no duplicates from the lost part.
  const std::string log = test::read_text(dir / "b" / "train_log.csv");
  CHECK(log.rfind("step,lr,grad_norm,loss,mse,seconds\n", 0) == 0);
  CHECK(std::count(log.begin(), log.end(), '\n') == 1 + 10);
}

TEST_CASE("trainer: loss goes down, validation runs, a wrong checkpoint is a clear error", "[unit][trainer]") {
  test::TempDir dir;
  Net net;
  TrainConfig c = small_config();
  c.steps = 60;
  c.val_every = 20;
  int validations = 0;
  Trainer t(c, *net, dir.path().string());
  const TrainResult r = t.fit(
      regression(net),
      [&](int64_t) {
        ++validations;
        return std::map<std::string, double>{{"val", 1.0}};
      },
      false);
  CHECK(validations == 3);  // steps 20, 40 and the end
  CHECK(r.last_train.at("mse") < 0.05);
  struct OtherImpl : torch::nn::Module {
    OtherImpl() { register_module("fc", torch::nn::Linear(3, 3)); }
  };
  OtherImpl other;
  Trainer wrong(c, other, dir.path().string());
  CHECK_THROWS_WITH(wrong.resume(), Catch::Matchers::Contains("cannot load the checkpoint"));
  // The newest checkpoint damaged: its optimizer state, then its step file.
  const std::filesystem::path newest = Trainer(c, *net, dir.path().string()).checkpoints().back();
  test::write_text(newest / "optimizer.pt", "not an archive");
  CHECK_THROWS_WITH(Trainer(c, *net, dir.path().string()).resume(),
                    Catch::Matchers::Contains(newest.string() + ": cannot load the checkpoint"));
  test::write_text(newest / "state.txt", "stop 3\n");
  CHECK_THROWS_WITH(Trainer(c, *net, dir.path().string()).resume(),
                    Catch::Matchers::Contains("state.txt: unreadable checkpoint state"));
}

TEST_CASE("trainer: a loss that is not finite stops the run, naming the step", "[unit][trainer]") {
  test::TempDir dir;
  Net net;
  TrainConfig c = small_config();
  Trainer t(c, *net, dir.path().string());
  const auto nan_at_3 = [&net](int64_t step, int64_t) {
    const auto loss = net->forward(torch::ones({2, 4})).sum() * (step == 3 ? NAN : 1.0);
    return LossTerms{loss, {}};
  };
  CHECK_THROWS_WITH(t.fit(nan_at_3, {}, false), Catch::Matchers::Contains("training diverged at step 3: loss nan"));
}

TEST_CASE("trainer: a tokens term is counted for the rate, not logged as a loss", "[unit][trainer]") {
  test::TempDir dir;
  Net net;
  TrainConfig c = small_config();
  c.steps = 4;  // 2 micro-batches each
  c.log_every = 1;
  c.tensorboard = false;
  Trainer t(c, *net, dir.path().string());
  const TrainStepFn base = regression(net);
  const TrainResult r = t.fit(
      [&](int64_t step, int64_t micro) {
        LossTerms terms = base(step, micro);
        terms.tokens = static_cast<double>(10 * step + micro);
        return terms;
      },
      {}, false);
  // sum over steps 0..3 and micro 0..1 of 10 * step + micro
  CHECK(r.tokens == Approx(2 * 10 * (0 + 1 + 2 + 3) + 4 * 1));
  CHECK(r.last_train.count("tokens") == 0);
  const std::string log = test::read_text(dir.path() / "train_log.csv");
  CHECK(log.find("tokens") == std::string::npos);
  CHECK(log.find("mse") != std::string::npos);
}

TEST_CASE("trainer: a step without a scalar loss, or logging a term named loss, is refused", "[unit][trainer]") {
  test::TempDir dir;
  Net net;
  TrainConfig c = small_config();
  c.steps = 1;
  c.tensorboard = false;
  const TrainStepFn base = regression(net);
  Trainer none(c, *net, (dir.path() / "none").string());
  CHECK_THROWS_WITH(none.fit([](int64_t, int64_t) { return LossTerms{}; }, {}, false),
                    Catch::Contains("train step returned no scalar loss"));
  Trainer twice(c, *net, (dir.path() / "twice").string());
  CHECK_THROWS_WITH(twice.fit(
                        [&](int64_t step, int64_t micro) {
                          LossTerms terms = base(step, micro);
                          terms.logged["loss"] = terms.loss.detach();
                          return terms;
                        },
                        {}, false),
                    Catch::Contains("train step logs a term named \"loss\" besides its loss"));
}
