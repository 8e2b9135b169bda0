#include "framework/runtime/runtime.h"

#include "framework/config/config.h"
#include "framework/runtime/error.h"
#include "framework/runtime/log.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Context.h>
#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <link.h>
#include <malloc.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

namespace egom2p {
namespace {

bool g_allocator_tuned = false;

int collect_blas(dl_phdr_info* info, size_t, void* data) {
  auto* out = static_cast<std::string*>(data);
  const char* name = info->dlpi_name;
  if (name && (std::strstr(name, "libblas") || std::strstr(name, "openblas")) && out->empty())
    *out = std::filesystem::weakly_canonical(name).string();
  return 0;
}

}  // namespace

void tune_allocator() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  g_allocator_tuned = true;
}

void reexec_with_omp_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  const char* no = std::getenv("EGOM2P_NO_REEXEC");
  if (no && std::strcmp(no, "0") != 0) return;
  setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  execv("/proc/self/exe", argv);
  // exec failed (no /proc?): carry on with libgomp's default policy.
  log::warn("runtime: could not re-exec with OMP_WAIT_POLICY=PASSIVE: {}", std::strerror(errno));
}

void set_threads(int64_t threads) {
  at::set_num_threads(static_cast<int>(threads));
  // The pthreads OpenBLAS that Debian's LibTorch loads for fp32 matmuls keeps its own pool (all
  // cores) that at::set_num_threads does not reach: without this, 2 ranks of 1 thread each still
  // run 2 BLAS threads each.
  using SetThreads = void (*)(int);
  if (auto fn = reinterpret_cast<SetThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    fn(static_cast<int>(threads));
}

RunContext init_runtime(const RuntimeConfig& runtime, int64_t seed, const std::string& out) {
  if (runtime.tune_allocator) tune_allocator();  // before the run's first tensor
  RunContext ctx;
  ctx.seed = seed;
  ctx.out = out;
  // All cores by default, shared among the ranks a launcher started on this machine (torchrun
  // and `--nproc` set LOCAL_WORLD_SIZE), so that N local ranks do not oversubscribe the cores.
  int64_t local_ranks = 1;
  if (const char* v = std::getenv("LOCAL_WORLD_SIZE")) local_ranks = std::max<int64_t>(1, std::atoll(v));
  ctx.num_threads =
      runtime.threads > 0 ? runtime.threads : std::max<int64_t>(1, std::thread::hardware_concurrency() / local_ranks);
  set_threads(ctx.num_threads);
  {  // `seed` drives every RNG of the run, LibTorch's default generator (weight init) included
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_current_seed(static_cast<uint64_t>(seed));
  }
  ctx.device = c10::Device(runtime.device);
  if (ctx.device.is_cuda() && !at::hasCUDA())
    throw UsageError(fmt::format("runtime.device is '{}' but this LibTorch build has no CUDA", runtime.device));
  return ctx;
}

MemoryUsage memory_usage() {
  MemoryUsage m;
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    const int64_t kib = std::atoll(line.c_str() + colon + 1);  // "   1234 kB"
    if (key == "VmRSS") m.rss = kib * 1024;
    if (key == "VmHWM") m.peak_rss = kib * 1024;
    if (key == "RssAnon") m.rss_anon = kib * 1024;
    if (key == "RssFile") m.rss_file = kib * 1024;
  }
  return m;
}

std::string describe_runtime() {
  std::string blas;
  dl_iterate_phdr(collect_blas, &blas);
  const char* wait = std::getenv("OMP_WAIT_POLICY");
  return fmt::format("threads {}, BLAS {}, OMP_WAIT_POLICY {}, malloc {}", at::get_num_threads(),
                     blas.empty() ? "?" : blas, wait ? wait : "unset", g_allocator_tuned ? "tuned" : "default");
}

}  // namespace egom2p
