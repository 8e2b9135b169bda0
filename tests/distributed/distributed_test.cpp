// Slow (label `slow`, budget ~60 s on 2 cores): data-parallel training on c10d / Gloo over
// loopback. Ranks are this executable run again as workers (tests/distributed/worker.h).
#include "framework/io/module_io.h"
#include "tests/distributed/worker.h"
#include "tests/test_support.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <sstream>

using namespace egom2p;
namespace fs = std::filesystem;

namespace {

using Env = std::map<std::string, std::string>;

/// Runs `scenario` as one process, or as `world` ranks on loopback; returns each rank's exit code.
std::vector<int> run_ranks(const std::string& scenario, int world, const fs::path& out, Env extra = {},
                           const std::map<int, Env>& per_rank = {}, double timeout_s = 120) {
  fs::create_directories(out);
  const int port = test::free_loopback_port();
  std::vector<int> pids;
  for (int r = 0; r < world; ++r) {
    Env env = extra;
    env["EGOM2P_DIST_WORKER"] = scenario;
    env["EGOM2P_DIST_OUT"] = out.string();
    if (world > 1) {
      env["RANK"] = std::to_string(r);
      env["WORLD_SIZE"] = std::to_string(world);
      env["MASTER_ADDR"] = "127.0.0.1";
      env["MASTER_PORT"] = std::to_string(port);
    }
    if (per_rank.count(r))
      for (const auto& [k, v] : per_rank.at(r)) env[k] = v;
    pids.push_back(test::spawn_worker(env, (out / ("rank" + std::to_string(r) + ".log")).string()));
  }
  std::vector<int> codes;
  for (int pid : pids) codes.push_back(test::wait_worker(pid, timeout_s));
  return codes;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream cells(line);
  std::string cell;
  while (std::getline(cells, cell, ',')) out.push_back(cell);
  return out;
}

std::string log_of(const fs::path& out, int rank) {
  return test::read_text(out / ("rank" + std::to_string(rank) + ".log"));
}

/// Largest difference between two lists of tensors the workers saved (save_flat).
double max_difference(const fs::path& a, const fs::path& b) {
  std::vector<at::Tensor> ta, tb;
  torch::load(ta, a.string());
  torch::load(tb, b.string());
  REQUIRE(!ta.empty());
  REQUIRE(ta.size() == tb.size());
  double worst = 0;
  for (size_t i = 0; i < ta.size(); ++i) {
    REQUIRE(ta[i].sizes() == tb[i].sizes());
    worst = std::max(worst, (ta[i].to(at::kDouble) - tb[i].to(at::kDouble)).abs().max().item<double>());
  }
  return worst;
}

}  // namespace

TEST_CASE("Distributed: 2 ranks x batch B train EgoM2P to the weights of 1 process x 2B", "[slow][distributed]") {
  test::TempDir dir;
  const Env env{{"EGOM2P_DIST_STEPS", "6"}, {"EGOM2P_DIST_BATCH", "8"}};
  REQUIRE(run_ranks("egom2p", 1, dir / "one", env) == std::vector<int>{0});
  const auto codes = run_ranks("egom2p", 2, dir / "two", env);
  INFO(log_of(dir / "two", 0) << log_of(dir / "two", 1));
  REQUIRE(codes == std::vector<int>{0, 0});
  // Training moved the weights; the two runs moved them alike (fp32: only summation order differs).
  CHECK(max_difference(dir / "one" / "final.pt", dir / "two" / "final.pt") < 2e-5);
  CHECK(max_difference(dir / "one" / "final.pt", dir / "one" / "initial.pt") > 1e-3);
  // The log (rank 0's, with the terms averaged over the ranks) starts as one process's does.
  CHECK(test::read_text(dir / "one" / "train_log.csv").substr(0, 60) ==
        test::read_text(dir / "two" / "train_log.csv").substr(0, 60));
}

TEST_CASE("Distributed: a VQ-VAE tokenizer (EMA codebook, dead-code replacement) trains alike on 2 ranks",
          "[slow][distributed]") {
  test::TempDir dir;
  const Env env{{"EGOM2P_DIST_STEPS", "5"}, {"EGOM2P_DIST_BATCH", "8"}};
  REQUIRE(run_ranks("vqvae", 1, dir / "one", env) == std::vector<int>{0});
  const auto codes = run_ranks("vqvae", 2, dir / "two", env);
  INFO(log_of(dir / "two", 0) << log_of(dir / "two", 1));
  REQUIRE(codes == std::vector<int>{0, 0});
  // The codebook (quantizer.embed) and its EMA usage are buffers: compared too.
  CHECK(max_difference(dir / "one" / "final.pt", dir / "two" / "final.pt") < 1e-4);
  CHECK(max_difference(dir / "one" / "final.pt", dir / "one" / "initial.pt") > 1e-2);
  // Every code was dead at the start and re-seeded from the (gathered) batch: as many codes were
  // replaced in the first step (the mean over its 2 micro-batches) as in one process.
  auto first_replaced = [&](const fs::path& run) {
    std::istringstream log(test::read_text(run / "train_log.csv"));
    std::string header, first;
    std::getline(log, header);
    std::getline(log, first);
    const auto names = split(header), values = split(first);
    const auto at = std::find(names.begin(), names.end(), "codes_replaced");
    REQUIRE(at != names.end());
    REQUIRE(static_cast<size_t>(at - names.begin()) < values.size());
    return std::stod(values[static_cast<size_t>(at - names.begin())]);
  };
  CHECK(first_replaced(dir / "two") >= 8);  // all 16 in the first micro-batch
  CHECK(first_replaced(dir / "two") == first_replaced(dir / "one"));
}

TEST_CASE("Distributed: a rank that dies or hangs stops the other with an error, a restart resumes",
          "[slow][distributed]") {
  test::TempDir dir;
  const Env env{{"EGOM2P_DIST_STEPS", "40"}, {"EGOM2P_DIST_BATCH", "8"}, {"EGOM2P_DIST_TIMEOUT_S", "4"}};
  SECTION("killed") {
    const auto t0 = std::chrono::steady_clock::now();
    const auto codes = run_ranks("egom2p", 2, dir / "run", env,
                                 {{1, {{"EGOM2P_DIST_FAULT", "die"}, {"EGOM2P_DIST_FAULT_STEP", "5"}}}}, 60);
    const std::string log0 = log_of(dir / "run", 0);
    INFO(log0);
    CHECK(codes[1] == 128 + SIGKILL);
    CHECK(codes[0] == 1);
    CHECK(log0.find("rank 0 of 2") != std::string::npos);
    CHECK(log0.find("failed") != std::string::npos);
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 30);
  }
  SECTION("hung") {
    const int port = test::free_loopback_port();
    Env common = env;
    common["EGOM2P_DIST_WORKER"] = "egom2p";
    common["EGOM2P_DIST_OUT"] = (dir / "run").string();
    common["WORLD_SIZE"] = "2";
    common["MASTER_ADDR"] = "127.0.0.1";
    common["MASTER_PORT"] = std::to_string(port);
    fs::create_directories(dir / "run");
    Env r0 = common, r1 = common;
    r0["RANK"] = "0";
    r1["RANK"] = "1";
    r1["EGOM2P_DIST_FAULT"] = "hang";
    r1["EGOM2P_DIST_FAULT_STEP"] = "5";
    const int p0 = test::spawn_worker(r0, (dir / "run" / "rank0.log").string());
    const int p1 = test::spawn_worker(r1, (dir / "run" / "rank1.log").string());
    const int code0 = test::wait_worker(p0, 60);
    ::kill(p1, SIGKILL);
    test::wait_worker(p1, 10);
    const std::string log0 = log_of(dir / "run", 0);
    INFO(log0);
    CHECK(code0 == 1);
    CHECK(log0.find("timeout") != std::string::npos);
  }
  // The last checkpoint (step 4: written every 2 steps, the fault came at step 5) is whole...
  const fs::path last = dir / "run" / "checkpoints" / "step_0000000004";
  REQUIRE(fs::exists(last / "state.txt"));
  CHECK(!fs::exists(dir / "run" / "checkpoints" / "step_0000000006"));
  // ... and one process continues from it.
  Env resume = env;
  resume["EGOM2P_DIST_STEPS"] = "8";
  resume["EGOM2P_DIST_RESUME"] = "1";
  const auto codes = run_ranks("egom2p", 1, dir / "run", resume);
  const std::string log = log_of(dir / "run", 0);
  INFO(log);
  CHECK(codes == std::vector<int>{0});
  CHECK(log.find("resumed at step 4") != std::string::npos);
  CHECK(log.find("8 steps") != std::string::npos);
}

namespace {

/// Every tensor of a LibTorch module archive, by its dotted path (submodules are sub-archives).
void flatten(torch::serialize::InputArchive& archive, const std::string& prefix,
             std::map<std::string, at::Tensor>& out) {
  for (const std::string& key : archive.keys()) {
    at::Tensor t;
    if (archive.try_read(key, t)) {
      out[prefix + key] = t;
      continue;
    }
    torch::serialize::InputArchive sub;
    if (archive.try_read(key, sub)) flatten(sub, prefix + key + ".", out);
  }
}

double max_module_difference(const fs::path& a, const fs::path& b) {
  std::map<std::string, at::Tensor> ta, tb;
  torch::serialize::InputArchive ia, ib;
  ia.load_from(a.string());
  ib.load_from(b.string());
  flatten(ia, "", ta);
  flatten(ib, "", tb);
  REQUIRE(ta.size() > 10);
  REQUIRE(ta.size() == tb.size());
  double worst = 0;
  for (const auto& [k, t] : ta) {
    REQUIRE(tb.count(k));
    worst = std::max(worst, (t.to(at::kDouble) - tb.at(k).to(at::kDouble)).abs().max().item<double>());
  }
  return worst;
}

}  // namespace

TEST_CASE("Distributed: ranks whose steps log different terms stop with an error naming them", "[slow][distributed]") {
  test::TempDir dir;
  const Env env{{"EGOM2P_DIST_STEPS", "4"}, {"EGOM2P_DIST_BATCH", "8"}, {"EGOM2P_DIST_TIMEOUT_S", "10"}};
  const auto codes = run_ranks("egom2p", 2, dir / "run", env, {{1, {{"EGOM2P_DIST_EXTRA_TERM", "1"}}}}, 60);
  const std::string log1 = log_of(dir / "run", 1);
  INFO(log1);
  CHECK(codes[0] == 1);
  CHECK(codes[1] == 1);
  CHECK(log1.find("return different loss terms") != std::string::npos);
  CHECK(log1.find("extra") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "run" / "model.pt"));
}

TEST_CASE("CLI: egom2p train --nproc 2 trains the weights of --nproc 1, and a bad rank environment is refused",
          "[slow][distributed][cli]") {
  test::TempDir dir;
  const std::string bin = EGOM2P_BINARY;
  const auto db = test::run_command(bin + " bench tokendb --out " + (dir / "db").string() + " --tokens 2e5 --keep");
  REQUIRE(db.exit_code == 0);
  auto train = [&](const std::string& out, const std::string& extra) {
    return test::run_command(
        bin + " train --config " + EGOM2P_SOURCE_DIR "/configs/pretrain/tiny.yaml --set pretrain.tokens=" +
        (dir / "db").string() + " --set out=" + (dir / out).string() +
        " --set train.steps=4 --set train.batch_size=4 --set train.accumulation=2 --set runtime.threads=1"
        " --set model.dim=48 --set model.encoder_layers=1 --set model.decoder_layers=1 --set pretrain.precision=fp32"
        " --set pretrain.val_batches=2 --set pretrain.total_tokens=0 --set pretrain.warmup_tokens=0"
        " --set train.warmup_steps=1 --set train.tensorboard=false " +
        extra);
  };
  const auto one = train("one", "--nproc 1");
  INFO(one.output);
  REQUIRE(one.exit_code == 0);
  const auto two = train("two", "--nproc 2");
  INFO(two.output);
  REQUIRE(two.exit_code == 0);
  CHECK(two.output.find("2 ranks x 1 samples per micro-batch") != std::string::npos);
  CHECK(max_module_difference(dir / "one" / "model.pt", dir / "two" / "model.pt") < 2e-5);
  // Rank 0 alone reports: one validation line, one summary.
  auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  CHECK(count(two.output, "train: step 4: val") == 1);
  CHECK(count(two.output, "weights in") == 1);

  SECTION("a batch that does not split over the ranks") {
    const auto odd = train("odd", "--nproc 2 --set train.batch_size=6 --set train.accumulation=2");
    CHECK(odd.exit_code != 0);
    CHECK(odd.output.find("do not split over 2 ranks") != std::string::npos);
  }
  SECTION("WORLD_SIZE without a master") {
    const auto bad =
        test::run_command("env WORLD_SIZE=2 RANK=0 " + bin +
                          " train --config " EGOM2P_SOURCE_DIR "/configs/pretrain/tiny.yaml --set pretrain.tokens=" +
                          (dir / "db").string() + " --set out=" + (dir / "bad").string());
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("needs MASTER_ADDR and MASTER_PORT") != std::string::npos);
  }
  SECTION("a rank alone at the rendezvous gives up after distributed.timeout_s") {
    const auto start = std::chrono::steady_clock::now();
    const auto alone = test::run_command(
        "env WORLD_SIZE=2 RANK=0 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(test::free_loopback_port()) +
        " " + bin + " train --config " EGOM2P_SOURCE_DIR "/configs/pretrain/tiny.yaml --set pretrain.tokens=" +
        (dir / "db").string() + " --set out=" + (dir / "alone").string() + " --set distributed.timeout_s=2");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(alone.exit_code == 1);
    CHECK(alone.output.find("rank 0 of 2: cannot join the rendezvous") != std::string::npos);
    CHECK(alone.output.find("within 2 s") != std::string::npos);
    CHECK(seconds < 60);
    CHECK_FALSE(fs::exists(dir / "alone" / "model.pt"));
  }
}
